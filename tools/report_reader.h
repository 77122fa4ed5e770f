#pragma once
// Reading JSON files back, and the per-surface entries of a `wavelux solve --report`
// (pipeline/report.h writes them), every problem located by file and JSON path.

#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace wavelux::tools {

// The parsed contents of `path`. Throws IoError when it cannot be read and SceneError when it
// is not JSON.
nlohmann::json ReadJsonFile(const std::string& path);

// The "surfaces" array of a solve report; SceneError at /surfaces when there is none.
const nlohmann::json& ReportSurfaces(const nlohmann::json& report, const std::string& path);

// Entry `k` of the surfaces: its "index", a non-negative integer, and its "radiance", three
// finite numbers (R, G, B); SceneError at /surfaces/k/… otherwise.
std::uint64_t ReportSurfaceIndex(const nlohmann::json& surface, const std::string& path,
                                 std::size_t k);
std::array<double, 3> ReportSurfaceRadiance(const nlohmann::json& surface, const std::string& path,
                                            std::size_t k);

}  // namespace wavelux::tools
