#pragma once
// MGF lexing: a file read as logical lines of tokens separated by white space. A line ending
// in '\' continues on the next one (the backslash reads as a space), a trailing '\r' is
// dropped, and lines without tokens or whose first token starts with '#' are skipped.
// Numbers are read like strtod; bad ones are located errors.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"

namespace wavelux::mgf {

// One logical line: its tokens (the entity first) and the number of its first physical line.
struct Line {
    std::vector<std::string_view> tokens;  // views into the lexer's buffers
    int number = 0;                        // 1-based
};

// Reads a file line by line through a block buffer; the returned lines (without the '\n')
// stay valid until the next call.
class LineReader {
  public:
    explicit LineReader(const std::filesystem::path& path);
    ~LineReader();
    LineReader(const LineReader&) = delete;
    LineReader& operator=(const LineReader&) = delete;
    bool ok() const { return file_ != nullptr; }
    // The next line, or false at the end of the file.
    bool Next(std::string_view& line);

  private:
    static constexpr std::size_t kBlock = std::size_t(1) << 16;
    std::FILE* file_;
    std::string buf_;
    std::size_t pos_ = 0, end_ = 0;
    bool eof_ = false;
};

// Splits `s` at white space (as istream >> does) into views appended to `out`.
void Split(std::string_view s, std::vector<std::string_view>& out);

// The logical lines of an MGF file (see the top of this file).
class Lexer {
  public:
    explicit Lexer(const std::filesystem::path& path) : in_(path) {}
    bool ok() const { return in_.ok(); }
    // The next line with tokens that is not a comment; false at the end of the file. The
    // tokens stay valid until the next call.
    bool Next(Line& line);

  private:
    LineReader in_;
    std::string joined_;  // a line continued with '\'
    int number_ = 0;      // physical lines read
};

// `tok` as a number (decimal or hexadecimal, an optional sign, as strtod reads it). Throws
// SceneError at `at` when it is malformed or not finite.
double Number(std::string_view tok, const SourceLocation& at);

// Throws SceneError at `at` unless `l` has `lo` to `hi` arguments after its entity
// (hi = std::size_t(-1): no upper bound).
void CheckArgs(const Line& l, const SourceLocation& at, std::size_t lo, std::size_t hi);

}  // namespace wavelux::mgf
