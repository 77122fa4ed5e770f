#include "pipeline/report.h"

#include <numbers>

#include "clustering/cluster_transport.h"
#include "radiance/glossy_transport.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux {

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

nlohmann::json SettingsJson(const SolveSettings& s) {
    nlohmann::json j = nlohmann::json::object();
    for (const SettingSpec& spec : SettingTable()) {
        const std::string text = spec.text(s);
        if (spec.type == SettingType::Choice)
            j[std::string(spec.key)] = text;
        else if (spec.type == SettingType::Integer)
            j[std::string(spec.key)] = std::stoull(text);
        else
            j[std::string(spec.key)] = std::stod(text);
    }
    return j;
}

nlohmann::json RefinementPassesJson(const HierarchicalResult& result) {
    nlohmann::json passes = nlohmann::json::array();
    for (const RefineStats& r : result.refinements)
        passes.push_back({{"links", r.links},
                          {"kept", r.kept},
                          {"new", r.new_links},
                          {"split_receiver", r.split_receiver},
                          {"split_source", r.split_source},
                          {"split_visibility", r.split_visibility},
                          {"split_unreliable", r.split_unreliable},
                          {"split_self", r.split_self},
                          {"dropped_invisible", r.dropped_invisible},
                          {"rounds", r.rounds},
                          {"seconds", r.seconds}});
    return passes;
}

nlohmann::json SurfacesJson(const SolveRun& run) {
    nlohmann::json out = nlohmann::json::array();
    const RadiositySystem& sys = *run.system;
    for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i) {
        const Surface& s = run.scene.surfaces[i];
        const Rgb b = sys.solution().Average(i);
        const Rgb l = b * float(1.0 / std::numbers::pi);
        nlohmann::json e = {{"index", i},
                            {"name", s.name.str()},
                            {"side", s.back_side ? "back" : "front"},
                            {"material", run.scene.materials[s.material].name},
                            {"area", s.area},
                            {"radiance", ToJson(l)},
                            {"radiosity", ToJson(b)}};
        if (run.glossy && run.glossy->IsGlossy(i)) {
            // Glossy surfaces: the hemispherical average of the outgoing radiance and the
            // radiance leaving the surface's centre toward the camera.
            e["glossy"] = true;
            e["radiance_hemispherical"] = ToJson(l + run.glossy->AverageRadiance(sys, i));
            if (run.scene.has_camera) {
                const Vec3 to_eye = Normalize(run.scene.camera.eye - s.shape.Centroid());
                const Rgb toward = Dot(to_eye, s.normal) > 0
                                       ? l + run.glossy->OutgoingRadiance(sys, i, to_eye)
                                       : Rgb();
                e["radiance_to_camera"] = ToJson(toward);
            }
        }
        out.push_back(e);
    }
    return out;
}

nlohmann::json SolveReportJson(const SolveRun& run) {
    const RadiositySystem& sys = *run.system;
    nlohmann::json j;
    j["wavelux_version"] = "0.1.0";
    j["scene"] = SceneStatsJson(run.scene);
    j["settings"] = SettingsJson(run.settings);
    // What the auto settings resolved to.
    j["settings"]["oracle"] = ToString(run.oracle);
    j["settings"]["clustering"] = ToString(run.clustering);
    j["settings"]["transport"] = ToString(run.transport);
    j["elements"] = sys.hierarchy().size();
    std::size_t leaves = 0;
    for (NodeId n = 0; n < sys.hierarchy().size(); ++n) leaves += sys.hierarchy().node(n).IsLeaf();
    j["leaf_elements"] = leaves;
    nlohmann::json links;
    links["total"] = sys.links().size();
    nlohmann::json kinds;
    for (int k = 0; k < kLinkKindCount; ++k)
        kinds[ToString(LinkKind(k))] = sys.links().CountKind(LinkKind(k));
    links["by_kind"] = kinds;
    links["bytes_per_link"] = sys.BytesPerLink();
    j["links"] = links;
    if (run.clusters) {
        j["clusters"] = {{"transfer", ToString(run.clustering)},
                         {"visibility", ToString(run.clusters->settings().visibility)},
                         {"count", run.clusters->cluster_count()},
                         {"octree_depth", run.clusters->octree().Depth()},
                         {"bytes", run.clusters->MemoryBytes()}};
    } else {
        j["clusters"] = nullptr;
    }
    j["transport"] = ToString(run.transport);
    if (run.glossy) {
        std::size_t glossy_surfaces = 0;
        for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i)
            glossy_surfaces += run.glossy->IsGlossy(i);
        j["radiance"] = {{"glossy_surfaces", glossy_surfaces},
                         {"coefficients", run.glossy->coefficient_count()},
                         {"directional_cells", run.glossy->cell_count()},
                         {"cluster_tables", run.glossy->cluster_table_count()},
                         {"bytes", run.glossy->MemoryBytes()}};
    } else {
        j["radiance"] = nullptr;
    }
    j["iterations"] = run.result.total_iterations;
    j["residual"] = run.result.last.residual;
    j["converged"] = run.result.converged;
    j["budget_reached"] = run.result.budget_reached;
    j["refinement_passes"] = RefinementPassesJson(run.result);
    j["memory"] = {{"peak_rss_bytes", PeakRssBytes()},
                   {"nodes_bytes", sys.hierarchy().MemoryBytes()},
                   {"links_bytes", sys.links().MemoryBytes()}};
    j["times"] = run.times;
    j["counters"] = CountersJson();
    j["surfaces"] = SurfacesJson(run);
    return j;
}

}  // namespace wavelux
