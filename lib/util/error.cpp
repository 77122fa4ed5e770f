#include "util/error.h"

#include <fmt/format.h>

namespace wavelux {

std::string SourceLocation::ToString() const {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) s += fmt::format(":{}", line);
    if (!json_path.empty()) s += ": " + json_path;
    return s;
}

SceneError::SceneError(SourceLocation where, const std::string& what)
    : Error(where.ToString() + ": " + what), where_(std::move(where)), detail_(what) {}

IoError::IoError(const std::string& path, const std::string& what) : Error(path + ": " + what) {}

}  // namespace wavelux
