#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <system_error>
#include <vector>

#include "io/output_transaction.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {
namespace {

std::string ErrnoMessage(int err) {
    return std::generic_category().message(err);
}

// The process umask, read without modifying it (umask(2) can only be read by setting it,
// which would race with other threads creating files).
mode_t CurrentUmask() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("Umask:", 0) == 0)
            return static_cast<mode_t>(std::stoul(line.substr(6), nullptr, 8));
    }
    return 022;
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
    if (path_.empty()) throw IoError(path_, "empty output file name");
    std::vector<char> name(path_.begin(), path_.end());
    const std::string_view suffix = ".tmp.XXXXXX";
    name.insert(name.end(), suffix.begin(), suffix.end());
    name.push_back('\0');
    fd_ = mkostemp(name.data(), O_CLOEXEC);
    if (fd_ < 0) {
        throw IoError(path_, "cannot create temporary file: " + ErrnoMessage(errno));
    }
    temp_path_.assign(name.data());
    // mkstemp creates the file with mode 0600; give the result the permissions an ordinary
    // open(O_CREAT, 0666) would have.
    if (fchmod(fd_, 0666 & ~CurrentUmask()) != 0) {
        const int err = errno;
        Discard();
        throw IoError(path_, "cannot set permissions of temporary file: " + ErrnoMessage(err));
    }
}

AtomicFile::~AtomicFile() {
    if (!committed_) Discard();
}

void AtomicFile::Discard() noexcept {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    if (!temp_path_.empty()) {
        ::unlink(temp_path_.c_str());
        temp_path_.clear();
    }
}

void AtomicFile::Write(std::string_view data) {
    WAVELUX_CHECK(!committed_ && fd_ >= 0);
    while (!data.empty()) {
        const ssize_t n = ::write(fd_, data.data(), data.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            throw IoError(path_, "write failed: " + ErrnoMessage(errno));
        }
        data.remove_prefix(static_cast<size_t>(n));
    }
}

void AtomicFile::Commit() {
    WAVELUX_CHECK(!committed_ && fd_ >= 0);
    // fsync before rename so a crash cannot leave an empty file under the final name.
    if (::fsync(fd_) != 0) {
        const int err = errno;
        Discard();
        throw IoError(path_, "cannot flush output: " + ErrnoMessage(err));
    }
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
        const int err = errno;
        Discard();
        throw IoError(path_, "cannot close output: " + ErrnoMessage(err));
    }
    if (OutputTransaction* transaction = OutputTransaction::Current()) {
        // Renamed with the command's other outputs at the transaction's commit.
        std::string temp = std::move(temp_path_);
        temp_path_.clear();
        committed_ = true;
        transaction->Adopt(std::move(temp), path_);
        return;
    }
    if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
        const int err = errno;
        Discard();
        throw IoError(path_, "cannot rename temporary file into place: " + ErrnoMessage(err));
    }
    temp_path_.clear();
    committed_ = true;
}

void WriteFileAtomic(const std::string& path, std::string_view contents) {
    AtomicFile file(path);
    file.Write(contents);
    file.Commit();
}

}  // namespace wavelux
