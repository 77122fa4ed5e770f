#include "io/output_transaction.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <system_error>

#include "io/atomic_file.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {
namespace {
OutputTransaction* g_current = nullptr;
}  // namespace

OutputTransaction::OutputTransaction() {
    WAVELUX_CHECK(g_current == nullptr);
    g_current = this;
}

OutputTransaction::~OutputTransaction() {
    if (!committed_) DiscardAll();
    g_current = nullptr;
}

OutputTransaction* OutputTransaction::Current() {
    return g_current;
}

void OutputTransaction::CheckWritable(const std::string& path) {
    if (path.empty()) return;
    // Creating the temporary file is the whole test (missing directory, no permission,
    // a read-only or special file system); it is removed again at once.
    AtomicFile probe(path);
}

void OutputTransaction::Adopt(std::string temp, std::string target) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [other_temp, other_target] : files_) {
        if (other_target == target) {
            ::unlink(temp.c_str());
            throw IoError(target, "two outputs of this command would write the same file");
        }
    }
    files_.emplace_back(std::move(temp), std::move(target));
}

void OutputTransaction::Commit() {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < files_.size(); ++i) {
        if (std::rename(files_[i].first.c_str(), files_[i].second.c_str()) == 0) continue;
        const int err = errno;
        const std::string failed = files_[i].second;
        // The outputs renamed so far go with the rest: all of them or none.
        for (std::size_t j = 0; j < i; ++j) ::unlink(files_[j].second.c_str());
        for (std::size_t j = i; j < files_.size(); ++j) ::unlink(files_[j].first.c_str());
        files_.clear();
        throw IoError(failed, "cannot rename the output into place (no output was written): " +
                                  std::generic_category().message(err));
    }
    files_.clear();
    committed_ = true;
}

void OutputTransaction::DiscardAll() noexcept {
    for (const auto& [temp, target] : files_) ::unlink(temp.c_str());
    files_.clear();
}

}  // namespace wavelux
