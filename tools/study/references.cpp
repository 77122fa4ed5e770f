// The given references of the clustering study: a `wavelux solve --report` of the scene
// (per-surface radiance, the RGB mean, by surface index) or an OpenEXR image of the scene
// camera at its size. Every mismatch with the scene is refused before any solve.

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/exr.h"
#include "report_reader.h"
#include "study/study.h"
#include "util/error.h"

namespace wavelux::tools::study {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The per-surface RGB-mean radiance of a `wavelux solve --report`, by surface index.
std::vector<double> ReadReportRadiance(const std::string& path, const Scene& scene) {
    json j;
    try {
        j = ReadJsonFile(path);
    } catch (const IoError& e) {
        throw SettingsError(fmt::format("--reference {}", e.what()));
    }
    const json& surfaces = ReportSurfaces(j, path);
    if (surfaces.size() != scene.surfaces.size())
        throw SettingsError(fmt::format(
            "--reference {} has {} surfaces but {} has {}: the report is from a different scene",
            path, surfaces.size(), scene.source, scene.surfaces.size()));
    std::vector<double> out(surfaces.size(), 0.0);
    std::vector<bool> seen(surfaces.size(), false);
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const json& s = surfaces[k];
        const std::uint64_t index = ReportSurfaceIndex(s, path, k);
        const std::string at = fmt::format("/surfaces/{}/index", k);
        if (index >= out.size())
            throw SceneError(
                {path, 0, at},
                fmt::format("surface index {} out of range (the scene has {})", index, out.size()));
        if (seen[index])
            throw SceneError({path, 0, at}, fmt::format("surface index {} appears twice", index));
        seen[index] = true;
        const auto radiance = ReportSurfaceRadiance(s, path, k);
        out[index] = (radiance[0] + radiance[1] + radiance[2]) / 3.0;
    }
    return out;
}

}  // namespace

std::string SceneReference::Describe() const {
    switch (kind) {
        case ReferenceKind::Report:
            return fmt::format("the solve report `{}` (per-surface radiance)", file);
        case ReferenceKind::Image:
            return fmt::format(
                "the image `{}` ({}x{}); each run was rendered by final gather at {} spp and "
                "compared by relative RMSE and mean absolute relative error",
                file, image.width, image.height, kGatherSpp);
        case ReferenceKind::FineUnclustered:
        case ReferenceKind::FineOriented:
            return fmt::format(
                "a fine {} solve at ε = {:g} ({} links, {:.2f} s)",
                kind == ReferenceKind::FineUnclustered ? "unclustered" : "oriented-cluster", eps,
                links, seconds);
    }
    return "?";
}

const char* SceneReference::KindName() const {
    switch (kind) {
        case ReferenceKind::Report:
            return "report";
        case ReferenceKind::Image:
            return "image";
        case ReferenceKind::FineUnclustered:
            return "fine_unclustered";
        case ReferenceKind::FineOriented:
            return "fine_oriented";
    }
    return "?";
}

SceneReference ReadReference(const std::string& path, const Scene& scene) {
    SceneReference ref;
    ref.file = path;
    if (!fs::is_regular_file(path))
        throw SettingsError(fmt::format("--reference {}: no such file", path));
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".json") {
        ref.kind = ReferenceKind::Report;
        ref.radiance = ReadReportRadiance(path, scene);
    } else if (ext == ".exr") {
        ref.kind = ReferenceKind::Image;
        try {
            ref.image = ReadExr(path);
        } catch (const IoError& e) {
            throw SettingsError(fmt::format("--reference: {}", e.what()));
        }
        const Camera& cam = scene.camera;
        if (ref.image.width != cam.width || ref.image.height != cam.height)
            throw SettingsError(fmt::format(
                "--reference {} is {}x{} but the camera of {} renders {}x{}: the image is not of "
                "this scene's camera",
                path, ref.image.width, ref.image.height, scene.source, cam.width, cam.height));
    } else {
        throw SettingsError(fmt::format(
            "--reference {}: expected a solve report (.json) or an image (.exr)", path));
    }
    return ref;
}

}  // namespace wavelux::tools::study
