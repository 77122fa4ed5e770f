#include "output_files.h"

#include <cmath>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/output_transaction.h"
#include "io/png.h"
#include "util/error.h"
#include "util/log.h"

namespace wavelux::tools {

void CheckOutputDirectory(const std::string& path) {
    if (path.empty()) return;
    const auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw IoError(path, "output directory does not exist");
    if (std::filesystem::is_directory(path)) throw IoError(path, "is a directory, not a file");
    OutputTransaction::CheckWritable(path);
}

void CheckImageOutput(const std::string& exr_path, std::string_view flag) {
    CheckOutputFile(
        exr_path, ".exr",
        std::string(flag) +
            " must name an OpenEXR .exr file (the PNG preview is written beside it): " + exr_path);
    CheckOutputDirectory(PreviewPath(exr_path));
}

std::string PreviewPath(const std::string& exr_path) {
    std::filesystem::path png = exr_path;
    png.replace_extension(".png");
    return png.string();
}

void CheckOutputFile(const std::string& path, std::string_view extension,
                     const std::string& message) {
    if (std::filesystem::path(path).extension() != extension) throw SettingsError(message);
    CheckOutputDirectory(path);
}

nlohmann::json JsonNumber(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void WriteJsonFile(const std::string& path, const nlohmann::json& j) {
    // Invalid UTF-8 (a name in a file's own encoding) becomes U+FFFD rather than an error.
    WriteFileAtomic(path, j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

void WriteImageAndPreview(const std::string& exr_path, const Image& image,
                          const std::vector<std::pair<std::string, const Image*>>& layers,
                          double exposure) {
    WriteExr(exr_path, image, layers);
    WritePngPreview(PreviewPath(exr_path), image, exposure);
}

}  // namespace wavelux::tools
