#pragma once
// Crash-safe output files: data goes to a temporary file in the target's directory, which is
// renamed over the target only when the writer calls Commit(). Readers therefore see either the
// old file or the complete new one, never a partial write.

#include <string>
#include <string_view>

namespace wavelux {

class AtomicFile {
  public:
    // Creates "<path>.tmp.XXXXXX" next to `path`. Throws IoError if that is impossible
    // (missing directory, no permission, ...).
    explicit AtomicFile(std::string path);
    // Removes the temporary file unless Commit() succeeded. Never throws.
    ~AtomicFile();

    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    // The final destination.
    const std::string& path() const { return path_; }
    // The temporary file, for libraries that insist on opening a file name themselves
    // (OpenEXR, ...). They may truncate and rewrite it freely before Commit().
    const std::string& temp_path() const { return temp_path_; }
    bool committed() const { return committed_; }

    // Appends bytes to the temporary file through its descriptor.
    void Write(std::string_view data);

    // Flushes the temporary file to disk and renames it over path(), or, while an
    // OutputTransaction is open, hands it to the transaction to be renamed with the command's
    // other outputs. On failure the temporary file is removed, the target is left untouched and
    // IoError is thrown.
    void Commit();

  private:
    void Discard() noexcept;

    std::string path_;
    std::string temp_path_;
    int fd_ = -1;
    bool committed_ = false;
};

// Replaces the file at `path` with `contents` atomically.
void WriteFileAtomic(const std::string& path, std::string_view contents);

}  // namespace wavelux
