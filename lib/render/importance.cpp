#include "render/importance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "hierarchy/traversal.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/importance_field.h"
#include "system/node_module.h"
#include "system/radiosity_system.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/log.h"
#include "util/timer.h"
#include "visibility/visibility.h"

namespace wavelux {

namespace {

// Importance densities of B per node and, per node with directional radiance, Σ_bins of the
// density of its radiance (0 elsewhere).
struct ImportanceFields {
    std::vector<double> psi, directional;
    // The area-weighted mean over the input surfaces of the larger of the two densities, and
    // the directional adjoint's BinWeights() relative to it (empty without one).
    double mean = 0;
    std::vector<float> bin_weights;
};

// The adjoint facets of every module, refusing a module that lacks one for a role it has.
struct Adjoints {
    std::vector<std::unique_ptr<ModuleAdjoint>> modules;
    std::unique_ptr<LinkAdjoint> element;
    std::array<LinkAdjoint*, kLinkKindCount> by_kind{};
    NodeAdjoint* nodes = nullptr;
    DirectionalAdjoint* directional = nullptr;
};

Adjoints MakeAdjoints(const RadiositySystem& system, ImportanceField& field) {
    Adjoints out;
    for (const auto& module : system.modules()) {
        const bool link = module->link_transport() != nullptr;
        const bool nodes = module->node_module() != nullptr;
        const bool directional = module->directional_radiance() != nullptr;
        if (!link && !nodes && !directional) continue;
        std::unique_ptr<ModuleAdjoint> a = module->MakeAdjoint(system, field);
        const std::string name(module->name());
        auto refuse = [&](const char* what) {
            throw SettingsError("importance: module '" + name + "' " + what);
        };
        if (nodes && !(a && a->node_adjoint())) refuse("owns module nodes but has no adjoint");
        if (directional && !(a && a->directional_adjoint()))
            refuse("has directional radiance but no adjoint");
        if (link && !(a && a->link_adjoint())) refuse("transports links but has no adjoint");
        if (link) out.by_kind[std::size_t(module->link_transport()->kind())] = a->link_adjoint();
        if (nodes) out.nodes = a->node_adjoint();
        if (directional) out.directional = field.directional = a->directional_adjoint();
        out.modules.push_back(std::move(a));
    }
    out.element = system.element_transport().MakeElementAdjoint(system, field);
    out.by_kind[std::size_t(LinkKind::Surface)] = out.element.get();
    return out;
}

ImportanceFields SolveFields(const RadiositySystem& system, const Visibility& visibility,
                             const Camera& camera, const ImportanceSettings& settings,
                             Interrupter* interrupter) {
    if (settings.rays_per_side < 1 || settings.iterations < 1 || !(settings.tolerance > 0) ||
        !(settings.floor > 0 && settings.floor <= 1))
        throw SettingsError("importance: invalid settings");
    const Hierarchy& h = system.hierarchy();
    const Scene& scene = system.scene();
    const std::size_t n_nodes = h.size();
    ProgressTask progress(interrupter, "Importance", std::uint64_t(settings.iterations) + 1);

    // Direct importance: primary hits per leaf.
    const int n = settings.rays_per_side;
    const CameraRays rays(camera);
    std::vector<NodeId> hit(std::size_t(n) * n, kNoNode);
    std::vector<Vec3> toward_eye(std::size_t(n) * n);
    tbb::parallel_for(0, n, [&](int j) {
        for (int i = 0; i < n; ++i) {
            const double px = (i + 0.5) * camera.width / n, py = (j + 0.5) * camera.height / n;
            std::uint32_t s = 0;
            Vec3 p;
            const Vec3 view = rays.Direction(px, py);
            if (!ResolveVisibleSurface(scene, visibility, rays.Origin(view), view, &s, &p))
                continue;
            const Vec2 uv = scene.surfaces[s].shape.ParameterOf(p);
            hit[std::size_t(j) * n + i] = h.Locate(s, uv.x, uv.y);
            toward_eye[std::size_t(j) * n + i] = -rays.Direction(px, py);
        }
    });
    std::vector<double> direct(n_nodes, 0.0);  // density on leaves
    std::vector<Vec3> eye(n_nodes);            // Σ density × direction toward the eye
    const double per_ray = 1.0 / (double(n) * n);
    for (std::size_t p = 0; p < hit.size(); ++p) {
        const NodeId leaf = hit[p];
        if (leaf == kNoNode || !(h.node(leaf).area > 0)) continue;
        const double w = per_ray / h.node(leaf).area;
        direct[leaf] += w;
        eye[leaf] += Normalize(toward_eye[p]) * w;
    }
    progress.Advance();

    // Reflectance with which B passes importance on, per input surface: the diffuse ρ_d, the
    // only reflection the solution's B has (glossy lobes reflect into the directional
    // radiance, or only in the final gather).
    bool any_glossy = false;
    for (const Material& m : scene.materials) any_glossy = any_glossy || m.IsGlossy();
    std::vector<float> pass(h.surface_count());
    for (std::uint32_t s = 0; s < h.surface_count(); ++s)
        pass[s] = std::min(0.999f, scene.materials[scene.surfaces[s].material].diffuse.Max());
    // The direct importance of every element (area mean of its leaves') and the mean direction
    // toward the eye it is seen from.
    for (NodeId root = 0; root < h.surface_count(); ++root)
        ForEachBottomUp(h, root, [&](NodeId node) {
            const double area = h.node(node).area;
            for (NodeId c : h.Children(node)) {
                const double share = area > 0 ? h.node(c).area / area : 0;
                direct[node] += direct[c] * share;
                eye[node] += eye[c] * share;
            }
        });

    std::vector<double> psi(n_nodes, 0.0), gathered(n_nodes, 0.0);
    ImportanceField field;
    field.hierarchy = &h;
    field.pass = pass;
    field.psi = psi;
    field.direct = direct;
    field.eye = eye;
    field.gathered = gathered;
    field.first_bounce = any_glossy && !system.directional();
    Adjoints adjoints = MakeAdjoints(system, field);
    DirectionalAdjoint* directional = adjoints.directional;
    if (directional)
        for (std::size_t p = 0; p < hit.size(); ++p)
            if (hit[p] != kNoNode && h.node(hit[p]).area > 0)
                directional->AddDirect(hit[p], toward_eye[p], per_ray / h.node(hit[p]).area);

    // Adjoint Jacobi sweeps: every link transposed by its transport's adjoint, then push-pull
    // over each surface's tree (module nodes hand theirs down through their adjoint).
    const LinkStore& store = system.links();
    const std::vector<Link>& links = store.links();
    // Push-pull over one surface's element tree: gathered importance passes down unchanged
    // and is pulled up area-weighted.
    auto push_pull = [&](NodeId root, double above) {
        PushPullWalk(
            h, root, above,
            [&](NodeId node, double inherited, double& total) {
                total = inherited + gathered[node];
            },
            [](NodeId, int, double total, double& below) { below = total; },
            [&](NodeId node, double total) { psi[node] = direct[node] + total; },
            [&](NodeId node) {
                double sum = 0;
                for (NodeId c : h.Children(node)) sum += psi[c] * h.node(c).area;
                const double area = h.node(node).area;
                psi[node] = area > 0 ? sum / area : 0.0;
            });
    };
    const std::size_t k = h.surface_count();
    std::vector<double> reflected(k, 0.0), down(k, 0.0);
    int sweeps = 0;
    Timer sweep_timer;
    for (int it = 0; it < settings.iterations; ++it) {
        ++sweeps;
        std::fill(gathered.begin(), gathered.end(), 0.0);
        if (directional) directional->BeginSweep();
        if (adjoints.nodes) {
            for (std::uint32_t s = 0; s < k; ++s) {
                reflected[s] = field.Reflected(NodeId(s));
                // Light of a module receiver lands on a directional root from directions the
                // adjoint does not follow: the mean of its directional reflection.
                if (directional) reflected[s] += directional->MeanReceiverImportance(NodeId(s));
            }
            adjoints.nodes->BeginSweep(reflected);
        }
        for (std::size_t first = 0, end = 0; first < links.size(); first = end) {
            const LinkKind kind = links[first].kind;
            for (end = first + 1; end < links.size() && links[end].kind == kind;) ++end;
            adjoints.by_kind[std::size_t(kind)]->Transpose(first, end - first, field);
        }
        if (adjoints.nodes) {
            adjoints.nodes->PushDown(down);
            // What module nodes above a directional root collect of its radiance, over all
            // directions.
            if (directional)
                for (std::uint32_t s = 0; s < k; ++s)
                    if (down[s] != 0)
                        directional->GatherUniform(NodeId(s), down[s] * h.node(NodeId(s)).area);
        }
        double change = 0, scale = 0;
        if (directional) std::tie(change, scale) = directional->EndSweep();
        std::vector<double> before = psi;
        for (std::uint32_t s = 0; s < k; ++s) push_pull(NodeId(s), down[s]);
        for (std::size_t i = 0; i < n_nodes; ++i) {
            change = std::max(change, std::abs(psi[i] - before[i]));
            scale = std::max(scale, psi[i] - direct[i]);  // what the links brought
        }
        progress.Advance();
        if (change <= settings.tolerance * scale) break;  // also when nothing flows at all
    }
    Log::Info("importance: {} sweeps over {} links in {:.2f} s{}", sweeps, links.size(),
              sweep_timer.Seconds(), directional ? ", directional on glossy elements" : "");
    // Module nodes (clusters): the area-weighted mean of their children.
    ForEachNodeBottomUp(h, [&](NodeId node) {
        if (h.IsElement(node) || !(h.node(node).area > 0)) return;
        double sum = 0;
        for (NodeId c : h.Children(node)) sum += psi[c] * h.node(c).area;
        psi[node] = sum / h.node(node).area;
    });

    ImportanceFields fields;
    if (directional) {
        fields.directional.assign(n_nodes, 0.0);
        for (NodeId node = 0; node < n_nodes; ++node)
            fields.directional[node] = directional->TotalImportance(node);
    }
    // A directional element matters as much as its B or its radiance in any direction does.
    double area = 0;
    for (NodeId root = 0; root < k; ++root) {
        const double larger =
            directional ? std::max(psi[root], fields.directional[root]) : psi[root];
        fields.mean += larger * h.node(root).area;
        area += h.node(root).area;
    }
    fields.mean = area > 0 ? fields.mean / area : 0;
    if (directional) fields.bin_weights = directional->BinWeights(fields.mean);
    fields.psi = std::move(psi);
    return fields;
}

}  // namespace

std::vector<double> SolveImportanceDensity(const RadiositySystem& system,
                                           const Visibility& visibility, const Camera& camera,
                                           const ImportanceSettings& settings,
                                           Interrupter* interrupter) {
    return SolveFields(system, visibility, camera, settings, interrupter).psi;
}

ImportanceWeights SolveImportance(const RadiositySystem& system, const Visibility& visibility,
                                  const Camera& camera, const ImportanceSettings& settings,
                                  Interrupter* interrupter) {
    ImportanceFields fields = SolveFields(system, visibility, camera, settings, interrupter);
    // A directional element matters as much as its B or its radiance in any direction does.
    std::vector<double>& psi = fields.psi;
    for (std::size_t i = 0; i < fields.directional.size(); ++i)
        psi[i] = std::max(psi[i], fields.directional[i]);
    const Hierarchy& h = system.hierarchy();
    const std::size_t n_nodes = psi.size();
    // Weights relative to the area-weighted mean density.
    const double mean = fields.mean;
    std::vector<float> weights(n_nodes, 1.0f);
    if (mean > 0)
        for (std::size_t i = 0; i < n_nodes; ++i)
            weights[i] = float(std::clamp(psi[i] / mean, settings.floor, 1 / settings.floor));
    // A module node (cluster) receives for all its surfaces: it takes the largest weight
    // among its children, so a link into it refines as far as its most important surface needs.
    ForEachNodeBottomUp(h, [&](NodeId node) {
        if (h.IsElement(node)) return;
        float w = 0;
        for (NodeId c : h.Children(node)) w = std::max(w, weights[c]);
        weights[node] = w;
    });
    ImportanceWeights out;
    out.node = std::move(weights);
    if (!fields.bin_weights.empty()) {
        out.directional = std::move(fields.bin_weights);
        const float lo = float(settings.floor), hi = float(1 / settings.floor);
        for (float& w : out.directional) w = mean > 0 ? std::clamp(w, lo, hi) : 1.0f;
    }
    return out;
}

}  // namespace wavelux
