#include "render/importance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "bsdf/brdf.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "visibility/visibility.h"

namespace wavelux {

std::vector<float> SolveImportance(const RadiositySystem& system, const Visibility& visibility,
                                   const Camera& camera, const ImportanceSettings& settings,
                                   Interrupter* interrupter) {
    if (settings.rays_per_side < 1 || settings.iterations < 1 ||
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
        }
    });
    std::vector<double> direct(n_nodes, 0.0);  // density on leaves
    const double per_ray = 1.0 / (double(n) * n);
    for (NodeId leaf : hit)
        if (leaf != kNoNode && h.node(leaf).area > 0) direct[leaf] += per_ray / h.node(leaf).area;
    progress.Advance();

    // Reflectance that passes importance on: diffuse plus the glossy lobe's.
    std::vector<float> pass(h.surface_count());
    for (std::uint32_t s = 0; s < h.surface_count(); ++s) {
        const Material& m = scene.materials[scene.surfaces[s].material];
        const Brdf brdf = Brdf::FromMaterial(m);
        pass[s] = std::min(0.999f, m.diffuse.Max() + brdf.glossy().Max());
    }

    // Adjoint Jacobi sweeps: gather along reversed links, then push-pull over each tree.
    std::vector<double> psi(n_nodes, 0.0), gathered(n_nodes, 0.0);
    const std::vector<Link>& links = system.links().links();
    const std::size_t block = std::size_t(system.basis().size() * system.basis().size());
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
    for (int it = 0; it < settings.iterations; ++it) {
        std::fill(gathered.begin(), gathered.end(), 0.0);
        for (const Link& l : links) {
            if (l.kind == LinkKind::Cluster || l.kind == LinkKind::ClusterSelf) continue;
            if (!h.IsElement(l.receiver) || !h.IsElement(l.source)) continue;
            const float k = system.links().Block(l, block)[0];
            const double as = h.node(l.source).area;
            if (!(k > 0) || !(as > 0)) continue;
            gathered[l.source] +=
                pass[h.Surface(l.receiver)] * k * (h.node(l.receiver).area / as) * psi[l.receiver];
        }
        double change = 0, scale = 0;
        std::vector<double> before = psi;
        for (NodeId root = 0; root < h.surface_count(); ++root) push_pull(push_pull, root, 0.0);
        for (std::size_t i = 0; i < n_nodes; ++i) {
            change = std::max(change, std::abs(psi[i] - before[i]));
            scale = std::max(scale, psi[i]);
        }
        progress.Advance();
        if (scale > 0 && change < 1e-4 * scale) break;
    }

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
    return weights;
}

}  // namespace wavelux
