#pragma once
// JSON views of library objects shared by `info`, `solve` and `bench` reports.

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace wavelux::tools {

nlohmann::json SceneStatsJson(const Scene& scene);
nlohmann::json ToJson(const Rgb& c);
nlohmann::json ToJson(const Vec3& v);
nlohmann::json CountersJson();

// Loads a scene and reports its warnings through the logger.
Scene LoadSceneVerbose(const std::string& spec);

}  // namespace wavelux::tools
