#include "report_reader.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "util/error.h"

namespace wavelux::tools {

using nlohmann::json;

json ReadJsonFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw IoError(path, "read failed");
    try {
        return json::parse(text.str());
    } catch (const json::parse_error& e) {
        throw SceneError({path, 0, ""}, fmt::format("not valid JSON ({})", e.what()));
    }
}

const json& ReportSurfaces(const json& report, const std::string& path) {
    if (!report.is_object() || !report.contains("surfaces") || !report["surfaces"].is_array())
        throw SceneError({path, 0, "/surfaces"},
                         "not a `wavelux solve --report` file: no \"surfaces\" array");
    return report["surfaces"];
}

std::uint64_t ReportSurfaceIndex(const json& surface, const std::string& path, std::size_t k) {
    if (!surface.is_object() || !surface.contains("index") ||
        !surface["index"].is_number_unsigned())
        throw SceneError({path, 0, fmt::format("/surfaces/{}/index", k)},
                         "expected a non-negative integer");
    return surface["index"].get<std::uint64_t>();
}

std::array<double, 3> ReportSurfaceRadiance(const json& surface, const std::string& path,
                                            std::size_t k) {
    const std::string at = fmt::format("/surfaces/{}/radiance", k);
    if (!surface.is_object() || !surface.contains("radiance") || !surface["radiance"].is_array() ||
        surface["radiance"].size() != 3)
        throw SceneError({path, 0, at}, "expected an array of 3 numbers");
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c) {
        const json& v = surface["radiance"][std::size_t(c)];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
            throw SceneError({path, 0, fmt::format("{}/{}", at, c)}, "expected a finite number");
        out[std::size_t(c)] = v.get<double>();
    }
    return out;
}

}  // namespace wavelux::tools
