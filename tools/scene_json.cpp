#include "scene_json.h"

#include "scene/loader.h"
#include "util/log.h"
#include "util/stats.h"

namespace wavelux::tools {

nlohmann::json ToJson(const Rgb& c) {
    return {c.r, c.g, c.b};
}
nlohmann::json ToJson(const Vec3& v) {
    return {v.x, v.y, v.z};
}

nlohmann::json SceneStatsJson(const Scene& scene) {
    const SceneStats st = scene.Stats();
    nlohmann::json j;
    j["source"] = scene.source;
    j["surfaces"] = st.surfaces;
    j["quads"] = st.quads;
    j["triangles"] = st.triangles;
    if (scene.flatland) j["segments"] = st.segments;
    j["two_sided_back_copies"] = st.two_sided;
    j["emitters"] = st.emitters;
    j["materials"] = st.materials;
    j["total_area"] = st.total_area;
    j["bounds"] = {{"min", ToJson(st.bounds.lo)}, {"max", ToJson(st.bounds.hi)}};
    nlohmann::json mats = nlohmann::json::array();
    for (const Material& m : scene.materials) {
        nlohmann::json mj{{"name", m.name},
                          {"diffuse", ToJson(m.diffuse)},
                          {"emission", ToJson(m.emission)},
                          {"two_sided", m.two_sided}};
        if (m.phong)
            mj["phong"] = {{"specular", ToJson(m.phong->specular)},
                           {"exponent", m.phong->exponent}};
        if (m.ward)
            mj["ward"] = {{"specular", ToJson(m.ward->specular)},
                          {"alpha_x", m.ward->alpha_x},
                          {"alpha_y", m.ward->alpha_y}};
        if (m.ggx)
            mj["ggx"] = {{"reflectance", ToJson(m.ggx->reflectance)},
                         {"roughness", m.ggx->roughness}};
        if (m.constant_albedo)
            mj["constant_albedo"] = {{"reflectance", ToJson(m.constant_albedo->reflectance)}};
        mats.push_back(std::move(mj));
    }
    j["material_list"] = std::move(mats);
    j["warnings"] = scene.warnings;
    return j;
}

nlohmann::json CountersJson() {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, value] : stats::Snapshot()) j[name] = value;
    return j;
}

Scene LoadSceneVerbose(const std::string& spec) {
    Scene scene = LoadScene(spec);
    for (const std::string& w : scene.warnings) Log::Warning("{}", w);
    return scene;
}

}  // namespace wavelux::tools
