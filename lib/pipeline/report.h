#pragma once
// JSON views of a solve for reports (`solve --report`, `bench`, `study`, `flatland solve`).

#include <nlohmann/json.hpp>

#include "pipeline/solve_run.h"
#include "util/rgb.h"

namespace wavelux {

nlohmann::json ToJson(const Rgb& c);
nlohmann::json ToJson(const Vec3& v);
// Counts, bounds and materials of a scene.
nlohmann::json SceneStatsJson(const Scene& scene);
// Every named counter (util/stats.h).
nlohmann::json CountersJson();
// Every setting of the table, by JSON key: numbers as numbers, choices as strings.
nlohmann::json SettingsJson(const SolveSettings& settings);
// One entry per refinement pass (links kept/new, splits, rounds, time).
nlohmann::json RefinementPassesJson(const HierarchicalResult& result);
// Per input surface: name, material, area, area-averaged radiance and radiosity (and for
// glossy surfaces the hemispherical average and the radiance toward the camera).
nlohmann::json SurfacesJson(const SolveRun& run);
// The whole report of a solve.
nlohmann::json SolveReportJson(const SolveRun& run);

}  // namespace wavelux
