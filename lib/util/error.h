#pragma once
// Typed exceptions for bad input and I/O failures. The library reports problems by throwing
// these; only tools/ turns them into messages and exit codes.

#include <stdexcept>
#include <string>

namespace wavelux {

// Where a problem was found: a file and, when known, a line or a JSON path.
struct SourceLocation {
    std::string file;
    int line = 0;           // 1-based; 0 when not applicable
    std::string json_path;  // e.g. "/materials/white/diffuse"

    std::string ToString() const;
};

// Base of all errors the library raises deliberately.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Malformed or physically invalid scene input (exit code 2 in the tool).
class SceneError : public Error {
  public:
    SceneError(SourceLocation where, const std::string& what);
    const SourceLocation& where() const { return where_; }
    const std::string& detail() const { return detail_; }

  private:
    SourceLocation where_;
    std::string detail_;
};

// A file could not be read or written.
class IoError : public Error {
  public:
    IoError(const std::string& path, const std::string& what);
};

// A caller passed an invalid setting (unknown basis name, negative epsilon, ...).
class SettingsError : public Error {
  public:
    using Error::Error;
};

// A solve whose iteration diverged (its changes grew sweep after sweep): the input is
// physically inconsistent, e.g. a surface reflecting more light than it receives (exit code 4
// in the tool).
class DivergenceError : public Error {
  public:
    using Error::Error;
};

// Long work was cancelled through its Interrupter.
class Cancelled : public Error {
  public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace wavelux
