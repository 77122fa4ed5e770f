#include "render/importance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>

#include "bsdf/brdf.h"
#include "oracle/importance_oracle.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "solver/transport_extension.h"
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
    std::unique_ptr<DirectionalAdjoint> adjoint;  // for its BinWeights()
};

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
            if (!ResolveVisibleSurface(scene, visibility, rays.eye(), rays.Direction(px, py), &s,
                                       &p))
                continue;
            const Vec2 uv = scene.surfaces[s].shape.ParameterOf(p);
            hit[std::size_t(j) * n + i] = h.Locate(s, uv.x, uv.y);
            toward_eye[std::size_t(j) * n + i] = -rays.Direction(px, py);
        }
    });
    // A module with directional radiance (glossy surfaces) follows the directional part of
    // the importance of its elements itself.
    std::unique_ptr<DirectionalAdjoint> directional;
    LinkKind directional_kind = LinkKind::Surface;
    for (const auto& ext : system.extensions()) {
        if (!ext->HasDirectionalRadiance()) continue;
        if (!(directional = ext->MakeDirectionalAdjoint(system)))
            throw SettingsError("importance: module '" + std::string(ext->name()) +
                                "' has directional radiance but no adjoint");
        directional_kind = ext->link_kind();
        break;
    }
    std::vector<double> direct(n_nodes, 0.0);  // density on leaves
    std::vector<Vec3> eye(n_nodes);            // Σ density × direction toward the eye
    const double per_ray = 1.0 / (double(n) * n);
    for (std::size_t p = 0; p < hit.size(); ++p) {
        const NodeId leaf = hit[p];
        if (leaf == kNoNode || !(h.node(leaf).area > 0)) continue;
        const double w = per_ray / h.node(leaf).area;
        direct[leaf] += w;
        eye[leaf] += Normalize(toward_eye[p]) * w;
        if (directional) directional->AddDirect(leaf, toward_eye[p], w);
    }
    progress.Advance();

    // Reflectance with which B passes importance on, per input surface: the diffuse ρ_d, the
    // only reflection the solution's B has (glossy lobes reflect into the directional
    // radiance, or only in the final gather).
    std::vector<Brdf> brdfs(scene.materials.size());  // per material
    bool any_glossy = false;
    for (std::size_t m = 0; m < brdfs.size(); ++m) {
        brdfs[m] = Brdf::FromMaterial(scene.materials[m]);
        any_glossy = any_glossy || !brdfs[m].IsDiffuse();
    }
    std::vector<float> pass(h.surface_count());
    for (std::uint32_t s = 0; s < h.surface_count(); ++s)
        pass[s] = std::min(0.999f, scene.materials[scene.surfaces[s].material].diffuse.Max());
    // The direct importance of every element (area mean of its leaves') and the mean direction
    // toward the eye it is seen from: children have larger ids than their parents.
    for (NodeId node = NodeId(n_nodes); node-- > 0;) {
        const NodeId parent = h.node(node).parent;
        if (!h.IsElement(node) || parent == kNoNode || !h.IsElement(parent)) continue;
        const double share = h.node(parent).area > 0 ? h.node(node).area / h.node(parent).area : 0;
        direct[parent] += direct[node] * share;
        eye[parent] += eye[node] * share;
    }
    // The module that owns module nodes (clusters) follows importance through them itself.
    std::unique_ptr<ModuleAdjoint> adjoint;
    if (const TransportExtension* owner = system.NodeExtension()) {
        adjoint = owner->MakeAdjoint(system);
        if (!adjoint)
            throw SettingsError("importance: module '" + std::string(owner->name()) +
                                "' owns module nodes but has no adjoint");
    }

    // Adjoint Jacobi sweeps: gather along reversed links, then push-pull over each surface's
    // tree (module nodes hand theirs down through the adjoint).
    std::vector<double> psi(n_nodes, 0.0), gathered(n_nodes, 0.0);
    const std::vector<Link>& links = system.links().links();
    // Each link's coupling for unit source radiosity (element links: the basis block's first
    // coefficient; module links, clusters included, as their module reports it).
    std::vector<float> coupling(links.size(), 0.0f);
    // Without a module keeping directional radiance (the radiosity transport), glossy lobes
    // reflect only in the final gather: light a
    // glossy element receives from direction d reaches the eye it is seen from with
    // π f_g(d, ω_eye), so its direct importance also passes back with that reflectance (the
    // first bounce's directional adjoint). Empty otherwise.
    const bool first_bounce = any_glossy && !directional;
    std::vector<float> toward_eye_reflectance(first_bounce ? links.size() : 0, -1.0f);
    tbb::parallel_for(std::size_t(0), links.size(), [&](std::size_t i) {
        const Link& l = links[i];
        if (first_bounce && h.IsElement(l.receiver) && h.IsElement(l.source) &&
            direct[l.receiver] > 0 && LengthSquared(eye[l.receiver]) > 0) {
            const Surface& surface = scene.surfaces[h.Surface(l.receiver)];
            const Brdf& brdf = brdfs[surface.material];
            if (!brdf.IsDiffuse()) {
                const Frame frame = ShadingFrame(surface.normal, scene.materials[surface.material]);
                const Vec3 d = Normalize(h.shape(l.source).ToPolygon().Centroid() -
                                         h.shape(l.receiver).ToPolygon().Centroid());
                const Vec3 wi = frame.ToLocal(d);
                const Vec3 wo = frame.ToLocal(Normalize(eye[l.receiver]));
                toward_eye_reflectance[i] =
                    wi.z > 0 && wo.z > 0
                        ? float(std::numbers::pi * brdf.EvaluateGlossy(wi, wo).Max())
                        : 0.0f;
            }
        }
        if (l.kind == LinkKind::Surface) {
            coupling[i] = system.links().Block(l, 1)[0];
        } else if (const TransportExtension* ext = system.ExtensionFor(l.kind)) {
            coupling[i] = float(ext->LinkCoupling(system, i));
        }
    });
    // Module links (clusters) into directional elements: the direction their light arrives
    // from, as the module reports it, in link order.
    std::vector<std::pair<std::size_t, Vec3>> arrival;
    if (directional) {
        for (std::size_t i = 0; i < links.size(); ++i) {
            const Link& l = links[i];
            if (l.kind == directional_kind || l.kind == LinkKind::Surface ||
                !h.IsElement(l.receiver) || !directional->IsDirectional(l.receiver))
                continue;
            IncomingIrradiance a;
            if (const TransportExtension* ext = system.ExtensionFor(l.kind);
                ext && ext->LinkIrradiance(system, i, &a))
                arrival.emplace_back(i, a.toward_source);
        }
    }
    // Push-pull over one surface's element tree: gathered importance passes down unchanged
    // and is pulled up area-weighted.
    auto push_pull = [&](auto&& self, NodeId node, double above) -> void {
        const double total = above + gathered[node];
        const Node& nd = h.node(node);
        if (nd.IsLeaf()) {
            psi[node] = direct[node] + total;
            return;
        }
        double sum = 0;
        for (NodeId c : h.Children(node)) {
            self(self, c, total);
            sum += psi[c] * h.node(c).area;
        }
        psi[node] = nd.area > 0 ? sum / nd.area : 0.0;
    };
    const std::size_t k = h.surface_count();
    std::vector<double> reflected(k, 0.0), down(k, 0.0);
    int sweeps = 0;
    Timer sweep_timer;
    for (int it = 0; it < settings.iterations; ++it) {
        ++sweeps;
        std::fill(gathered.begin(), gathered.end(), 0.0);
        if (directional) directional->BeginSweep();
        if (adjoint) {
            for (std::uint32_t s = 0; s < k; ++s) {
                reflected[s] = pass[s] * psi[s];
                // Light of a cluster receiver lands on a glossy root from directions the
                // adjoint does not follow: the mean of its directional reflection.
                if (directional) reflected[s] += directional->MeanReceiverImportance(NodeId(s));
            }
            adjoint->BeginSweep(reflected);
        }
        std::size_t next_arrival = 0;
        for (std::size_t i = 0; i < links.size(); ++i) {
            const Link& l = links[i];
            const float coupling_i = coupling[i];
            if (!(coupling_i > 0) || l.receiver == l.source) continue;
            double v = 0;  // importance the receiver passes back per unit irradiance
            if (!h.IsElement(l.receiver)) {
                v = adjoint->ReceiverImportance(i);
            } else {
                v = pass[h.Surface(l.receiver)] * psi[l.receiver];
                if (directional && directional->IsDirectional(l.receiver)) {
                    while (next_arrival < arrival.size() && arrival[next_arrival].first < i)
                        ++next_arrival;
                    if (l.kind == directional_kind)
                        v += directional->LinkReceiverImportance(i);
                    else if (next_arrival < arrival.size() && arrival[next_arrival].first == i)
                        v += directional->ReceiverImportance(l.receiver,
                                                             arrival[next_arrival].second);
                    else
                        v += directional->MeanReceiverImportance(l.receiver);
                } else if (first_bounce && toward_eye_reflectance[i] >= 0) {
                    v += toward_eye_reflectance[i] * std::min(direct[l.receiver], psi[l.receiver]);
                }
            }
            const double importance = coupling_i * h.node(l.receiver).area * v;
            if (h.IsElement(l.source)) {
                const double as = h.node(l.source).area;
                if (as > 0) gathered[l.source] += importance / as;
                // The radiance it sends toward the receiver: the cell the link reads (the
                // directional module's links) or every direction (another module's).
                if (directional && directional->IsDirectional(l.source)) {
                    Vec3 along;
                    if (l.kind == directional_kind) {
                        directional->GatherAtSource(i, importance);
                    } else if (const TransportExtension* ext = system.ExtensionFor(l.kind);
                               ext && ext->LinkDirection(system, i, &along)) {
                        directional->GatherToward(l.source, along, importance);
                    } else {
                        directional->GatherUniform(l.source, importance);
                    }
                }
            } else {
                adjoint->GatherAtSource(i, importance);
            }
        }
        if (adjoint) {
            adjoint->PushDown(down);
            // What clusters above a glossy root collect of its radiance, over all directions.
            if (directional)
                for (std::uint32_t s = 0; s < k; ++s)
                    if (down[s] != 0)
                        directional->GatherUniform(NodeId(s), down[s] * h.node(NodeId(s)).area);
        }
        double change = 0, scale = 0;
        if (directional) std::tie(change, scale) = directional->EndSweep();
        std::vector<double> before = psi;
        for (std::uint32_t s = 0; s < k; ++s) push_pull(push_pull, NodeId(s), down[s]);
        for (std::size_t i = 0; i < n_nodes; ++i) {
            change = std::max(change, std::abs(psi[i] - before[i]));
            scale = std::max(scale, psi[i] - direct[i]);  // what the links brought
        }
        progress.Advance();
        if (change <= settings.tolerance * scale) break;  // also when nothing flows at all
    }
    Log::Info("importance: {} sweeps over {} links in {:.2f} s{}", sweeps, links.size(),
              sweep_timer.Seconds(), directional ? ", directional on glossy elements" : "");
    // Module nodes (clusters): the area-weighted mean of their children (children first).
    for (NodeId node = 0; node < n_nodes; ++node) {
        if (h.IsElement(node) || !(h.node(node).area > 0)) continue;
        double sum = 0;
        for (NodeId c : h.Children(node)) sum += psi[c] * h.node(c).area;
        psi[node] = sum / h.node(node).area;
    }

    ImportanceFields fields;
    fields.psi = std::move(psi);
    if (directional) {
        fields.directional.assign(n_nodes, 0.0);
        for (NodeId node = 0; node < n_nodes; ++node)
            fields.directional[node] = directional->TotalImportance(node);
        fields.adjoint = std::move(directional);
    }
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
    double mean = 0, area = 0;
    for (NodeId root = 0; root < h.surface_count(); ++root) {
        mean += psi[root] * h.node(root).area;
        area += h.node(root).area;
    }
    mean = area > 0 ? mean / area : 0;
    std::vector<float> weights(n_nodes, 1.0f);
    if (mean > 0)
        for (std::size_t i = 0; i < n_nodes; ++i)
            weights[i] = float(std::clamp(psi[i] / mean, settings.floor, 1 / settings.floor));
    // A module node (cluster) receives for all its surfaces: it takes the largest weight
    // among its children, so a link into it refines as far as its most important surface needs.
    for (NodeId node = 0; node < n_nodes; ++node) {
        if (h.IsElement(node)) continue;
        float w = 0;
        for (NodeId c : h.Children(node)) w = std::max(w, weights[c]);
        weights[node] = w;
    }
    ImportanceWeights out;
    out.node = std::move(weights);
    if (fields.adjoint) {
        out.directional = fields.adjoint->BinWeights(mean);
        const float lo = float(settings.floor), hi = float(1 / settings.floor);
        for (float& w : out.directional) w = mean > 0 ? std::clamp(w, lo, hi) : 1.0f;
    }
    return out;
}

}  // namespace wavelux
