#pragma once
// OutputTransaction: the output files of one command, committed together. While a transaction
// is open, every AtomicFile (io/atomic_file.h) that commits hands its finished temporary file
// to it instead of renaming it; the transaction's Commit() renames them all over their targets,
// and a transaction destroyed without Commit() (an error, a cancellation) removes them, so a
// command leaves all of its outputs or none. One transaction at a time per process.

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace wavelux {

class OutputTransaction {
  public:
    OutputTransaction();
    // Removes every file written under the transaction unless Commit() succeeded.
    ~OutputTransaction();
    OutputTransaction(const OutputTransaction&) = delete;
    OutputTransaction& operator=(const OutputTransaction&) = delete;

    // Checks now that a file can be created at `path` (its directory exists and accepts a new
    // file), so that a command fails before its work rather than after it. Empty paths pass.
    // Throws IoError.
    static void CheckWritable(const std::string& path);

    // Renames every file written under the transaction over its target. When a rename fails,
    // the targets already renamed are removed with the rest and IoError is thrown.
    void Commit();

    // The open transaction, or null (for AtomicFile).
    static OutputTransaction* Current();
    // Takes a finished temporary file for `target` (for AtomicFile::Commit()). Throws IoError
    // when another output of the transaction has the same target.
    void Adopt(std::string temp, std::string target);

  private:
    void DiscardAll() noexcept;
    std::mutex mutex_;
    std::vector<std::pair<std::string, std::string>> files_;  // temporary file, target
    bool committed_ = false;
};

}  // namespace wavelux
