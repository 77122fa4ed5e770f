#include "scene/mgf_lexer.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace wavelux::mgf {

LineReader::LineReader(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "rb")) {}

LineReader::~LineReader() {
    if (file_) std::fclose(file_);
}

bool LineReader::Next(std::string_view& line) {
    for (;;) {
        const char* b = buf_.data() + pos_;
        if (const void* nl = std::memchr(b, '\n', end_ - pos_)) {
            const std::size_t len = std::size_t(static_cast<const char*>(nl) - b);
            line = {b, len};
            pos_ += len + 1;
            return true;
        }
        if (eof_) {
            if (pos_ == end_) return false;
            line = {b, end_ - pos_};  // last line without a newline
            pos_ = end_;
            return true;
        }
        // Keep the partial line, then fill the rest of the buffer (grown for long lines).
        std::memmove(buf_.data(), b, end_ - pos_);
        end_ -= pos_;
        pos_ = 0;
        if (buf_.size() - end_ < kBlock / 2) buf_.resize(std::max(buf_.size() * 2, kBlock));
        const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, file_);
        end_ += got;
        if (got == 0) eof_ = true;
    }
}

void Split(std::string_view s, std::vector<std::string_view>& out) {
    auto space = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    };
    std::size_t i = 0;
    const std::size_t n = s.size();
    while (i < n) {
        while (i < n && space(s[i])) ++i;
        const std::size_t start = i;
        while (i < n && !space(s[i])) ++i;
        if (i > start) out.push_back(s.substr(start, i - start));
    }
}

bool Lexer::Next(Line& line) {
    bool continued = false;
    int start = 0;
    for (;;) {
        std::string_view raw, text;
        const bool more = in_.Next(raw);
        if (!more) {
            if (!continued) return false;
            text = joined_;  // a continuation at the end of the file
        } else {
            ++number_;
            if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
            if (!continued) start = number_;
            if (!raw.empty() && raw.back() == '\\') {  // continued on the next line
                if (!continued) joined_.clear();
                joined_.append(raw.data(), raw.size() - 1);
                joined_ += ' ';
                continued = true;
                continue;
            }
            if (continued) {
                joined_ += raw;
                text = joined_;
                continued = false;
            } else {
                text = raw;
            }
        }
        line.tokens.clear();
        Split(text, line.tokens);
        if (!line.tokens.empty() && line.tokens[0][0] != '#') {
            line.number = start;
            return true;
        }
        if (!more) return false;
    }
}

namespace {

// strtod for what from_chars rejects (hexadecimal floats, out-of-range values, errors).
double SlowNumber(std::string_view tok, const SourceLocation& at) {
    const std::string s(tok);
    const char* b = s.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0') throw SceneError(at, fmt::format("malformed number '{}'", tok));
    if (!std::isfinite(v)) throw SceneError(at, fmt::format("non-finite number '{}'", tok));
    return v;
}

}  // namespace

double Number(std::string_view tok, const SourceLocation& at) {
    const char* b = tok.data();
    const char* end = b + tok.size();
    if (b != end && *b == '+' && b + 1 != end && b[1] != '-') ++b;  // strtod allows '+'
    double v = 0;
    const auto [p, ec] = std::from_chars(b, end, v);
    if (ec != std::errc{} || p != end) return SlowNumber(tok, at);
    if (!std::isfinite(v)) throw SceneError(at, fmt::format("non-finite number '{}'", tok));
    return v;
}

void CheckArgs(const Line& l, const SourceLocation& at, std::size_t lo, std::size_t hi) {
    const std::size_t n = l.tokens.size() - 1;
    if (n >= lo && n <= hi) return;
    std::string want = lo == hi                ? fmt::format("{}", lo)
                       : hi == std::size_t(-1) ? fmt::format("at least {}", lo)
                                               : fmt::format("{} to {}", lo, hi);
    throw SceneError(at, fmt::format("'{}' takes {} argument(s), got {}", l.tokens[0], want, n));
}

}  // namespace wavelux::mgf
