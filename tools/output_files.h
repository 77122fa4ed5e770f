#pragma once
// Output files of the commands: where they go is checked before any work, so that a typo does
// not cost a whole run, and reports and images are written atomically (io/atomic_file.h).

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/image.h"

namespace wavelux::tools {

// Throws IoError when no file can be created at `path` (a missing directory, no permission, a
// read-only file system). An empty path (the output was not asked for) passes.
void CheckOutputDirectory(const std::string& path);
// The PNG preview written beside image `exr_path` (the same name ending in .png).
std::string PreviewPath(const std::string& exr_path);
// Checks an image output given as `flag`: an OpenEXR .exr file whose preview can be written
// beside it.
void CheckImageOutput(const std::string& exr_path, std::string_view flag);

// Throws SettingsError(`message`) unless `path` ends in `extension`, then checks its directory.
void CheckOutputFile(const std::string& path, std::string_view extension,
                     const std::string& message);

// A JSON number, or null for NaN and infinities, which JSON cannot hold.
nlohmann::json JsonNumber(double v);

// Writes `j` indented by two spaces with a final newline, atomically. Throws IoError.
void WriteJsonFile(const std::string& path, const nlohmann::json& j);

// Writes `image` with its named `layers` as OpenEXR to `exr_path` and its PNG preview at
// `exposure` stops at PreviewPath(exr_path). Throws IoError.
void WriteImageAndPreview(const std::string& exr_path, const Image& image,
                          const std::vector<std::pair<std::string, const Image*>>& layers,
                          double exposure);

}  // namespace wavelux::tools
