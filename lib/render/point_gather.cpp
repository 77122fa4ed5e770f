#include "render/point_gather.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "basis/source_coupling.h"
#include "hierarchy/traversal.h"
#include "kernel/kernel.h"
#include "render/display.h"
#include "render/glossy_gather.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "solver/gather_push_pull.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

// Per leaf: the links (indices into the link store) re-gathered at its pixels with their
// strength and whether they get fresh rays, and the coefficient array W holding
// B_e + ρ·E_rest on every leaf.
struct GatherPlan {
    std::vector<std::uint32_t> offsets;  // node count + 1 (CSR over nodes; non-leaves empty)
    std::vector<std::uint32_t> strong;
    std::vector<float>
        strength;  // per entry of `strong`: its gathered irradiance; < 0: use stored V
    std::vector<float> total_strength;  // per node: sum of the strength of its fresh-ray links
    std::vector<float> weak_radiosity;  // Solution::B layout
};

GatherPlan MakePlan(const RadiositySystem& system, const FinalGatherSettings& settings) {
    const Hierarchy& h = system.hierarchy();
    const Solution& sol = system.solution();
    const LinkStore& links = system.links();
    const int m = sol.basis_size, stride = sol.stride();
    const std::size_t n = h.size();
    GatherPlan plan;
    plan.weak_radiosity.assign(n * std::size_t(stride), 0.0f);
    std::vector<std::vector<std::pair<std::uint32_t, float>>> per_leaf(n);
    std::vector<char> gathered_surface(h.surface_count());
    for (std::uint32_t s = 0; s < h.surface_count(); ++s)
        gathered_surface[s] =
            settings.sources == GatherSources::All ||
            system.scene().materials[system.scene().surfaces[s].material].IsEmitter();
    const Link* base = links.links().data();

    // Walk every tree top-down carrying the ancestors' links.
    // Irradiance of the links that are not re-gathered, accumulated top-down: each node holds
    // its own links' gathered coefficients plus its ancestors' pushed onto it.
    const Basis& basis = system.basis();
    std::vector<float> rest(n * std::size_t(stride), 0.0f);
    // Element ← element links are re-gathered from gathered sources whose light is B alone
    // (the re-gather sees B only): not from surfaces with directional radiance.
    const DirectionalRadiance* directional = system.directional();
    auto is_gathered = [&](const Link& l) {
        if (!h.IsElement(l.source) || !h.IsElement(l.receiver)) return false;
        const std::uint32_t s = h.Surface(l.source);
        return gathered_surface[s] && !(directional && directional->IsDirectional(s));
    };
    tbb::parallel_for(std::uint32_t(0), std::uint32_t(h.surface_count()), [&](std::uint32_t root) {
        // The re-gathered links of a node's ancestors and its own; what a node inherits is how
        // many entries belong to its ancestors.
        std::vector<std::uint32_t> chain;
        auto own = [&](NodeId node, std::size_t inherited, std::size_t& total_links) {
            chain.resize(inherited);
            float* total = rest.data() + std::size_t(node) * std::size_t(stride);
            // What the node module's receivers (clusters) above the surface pass down to it.
            if (node == root && system.node_module())
                system.ReceivedIrradiance(root, {total, std::size_t(stride)});
            for (const Link& l : links.Into(node)) {
                const std::size_t index = std::size_t(&l - base);
                if (is_gathered(l))
                    chain.push_back(std::uint32_t(index));
                else
                    GatherLink(system, index, {total, std::size_t(stride)});
            }
            total_links = chain.size();
        };
        auto push = [&](NodeId node, int child, std::size_t total_links, std::size_t& below) {
            const float* total = rest.data() + std::size_t(node) * std::size_t(stride);
            float* pushed = rest.data() +
                            std::size_t(h.Children(node)[std::size_t(child)]) * std::size_t(stride);
            for (int ch = 0; ch < 3; ++ch)
                basis.Push(h.shape(node).count, child, {total + ch * m, std::size_t(m)},
                           {pushed + ch * m, std::size_t(m)});
            below = total_links;
        };
        auto leaf = [&](NodeId node, std::size_t total_links) {
            chain.resize(total_links);
            const float* total = rest.data() + std::size_t(node) * std::size_t(stride);
            // Irradiance (coefficient 0) gathered across each re-gathered link: its strength.
            Rgb gathered_total;
            auto& mine = per_leaf[node];
            for (std::uint32_t li : chain) {
                const Link& l = base[li];
                const float k = links.Block(l, std::size_t(m * m))[0];
                const Rgb e = sol.Average(l.source) * k;
                mine.emplace_back(li, e.Average());
                gathered_total += e;
            }
            // Small, fully visible gathered links use their stored visibility (strength marked
            // negative). Partially visible ones are always re-tested: a stored fraction would
            // show the element mesh in the penumbra. Links no ray got through during
            // refinement are re-tested with a minimal ray share.
            const float threshold = float(settings.strong_fraction) * gathered_total.Average();
            for (auto& [li, e] : mine) {
                if (base[li].flags & kLinkOccluded)
                    e = 1e-30f;
                else if (e < threshold && base[li].visibility >= 1.0f)
                    e = -1.0f;
            }
            // W = B_e + ρ · (irradiance of the other links), the full expansion per channel.
            const std::uint32_t surface = h.Surface(node);
            const Rgb& rho = system.Reflectance(surface);
            const Rgb& be = system.EmittedRadiosity(surface);
            float* w = plan.weak_radiosity.data() + std::size_t(node) * stride;
            for (int c = 0; c < 3; ++c) {
                w[c * m] = be[c] + rho[c] * std::max(0.0f, total[c * m]);
                for (int k = 1; k < m; ++k) w[c * m + k] = rho[c] * total[c * m + k];
            }
        };
        PushPullWalk(h, NodeId(root), std::size_t(0), own, push, leaf, [](NodeId) {});
    });
    plan.offsets.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
        plan.offsets[i + 1] = plan.offsets[i] + std::uint32_t(per_leaf[i].size());
    plan.strong.reserve(plan.offsets[n]);
    plan.strength.reserve(plan.offsets[n]);
    plan.total_strength.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        for (const auto& [li, e] : per_leaf[i]) {
            plan.strong.push_back(li);
            plan.strength.push_back(e);
            if (e > 0) plan.total_strength[i] += e;
        }
    }
    return plan;
}

// Visible fraction of `source` from y (normal ny), kernel-weighted over stratified points.
double PointVisibility(const Visibility& vis, const Vec3& y, const Vec3& ny, const Polygon& source,
                       const Vec3& ns, int rays, Rng& rng) {
    constexpr int kMax = 64;
    rays = std::clamp(rays, 1, kMax);
    const int grid = int(std::ceil(std::sqrt(double(rays))));
    Segment segs[kMax];
    double weight[kMax];
    for (int k = 0; k < rays; ++k) {
        const double s = (k % grid + rng.Uniform()) / grid, t = (k / grid + rng.Uniform()) / grid;
        const Vec3 x = source.Sample(s, std::min(t, 0.999999));
        const Vec3 d = x - y;
        const double r2 = LengthSquared(d);
        weight[k] = r2 > 0 ? std::max(0.0, Dot(ny, d)) * std::max(0.0, -Dot(ns, d)) / (r2 * r2) : 0;
        segs[k] = {Vec3f(y), Vec3f(x)};
    }
    std::uint8_t visible[kMax];
    vis.VisibleBatch({segs, std::size_t(rays)}, {visible, std::size_t(rays)});
    double wsum = 0, vsum = 0;
    for (int k = 0; k < rays; ++k) {
        wsum += weight[k];
        vsum += weight[k] * visible[k];
    }
    return wsum > 0 ? vsum / wsum : 0.0;
}

// Draws per sharp lobe at a first reflection: one for a mirror-like lobe, more as the lobe
// widens toward the width a grid resolves (deeper reflections draw one).
int SharpLobeDraws(double lobe_width) {
    constexpr double kWidthPerDraw = 0.05;  // radians of half-width one draw covers
    const double draws = (lobe_width / kWidthPerDraw) * (lobe_width / kWidthPerDraw);
    return std::clamp(int(std::lround(draws)), 1, 16);
}

}  // namespace

// The gather at one surface point: the diffuse part from the plan, glossy lobes from
// GlossyGather, sharp lobes traced.
struct PointGather::Impl {
    Impl(const RadiositySystem& system, const Visibility& visibility,
         const FinalGatherSettings& settings)
        : system_(system),
          visibility_(visibility),
          settings_(settings),
          plan_(MakePlan(system, settings)),
          weak_(system, plan_.weak_radiosity, DisplayExtraLevels(system)),
          glossy_(system, visibility, settings.directional_resolution),
          ray_offset_(SurfaceRayOffset(system.scene())) {}

    // The diffuse radiance leaving point p of surface s (B/π with its strong links
    // re-gathered), and the leaf element holding p.
    Rgb Diffuse(std::uint32_t s, const Vec3& p, Rng& rng, GatherCounts& counts,
                NodeId* leaf_out = nullptr) const {
        const Hierarchy& h = system_.hierarchy();
        const Surface& surf = system_.scene().surfaces[s];
        const LinkStore& links = system_.links();
        const int m = system_.solution().basis_size, stride = system_.solution().stride();
        const Vec2 uv = surf.shape.ParameterOf(p);
        const NodeId leaf = h.Locate(s, uv.x, uv.y);
        // Irradiance is gathered about the shading normal (smooth shading of curved surfaces).
        const Vec3 n = system_.scene().ShadingNormal(s, uv);
        Rgb b = weak_.RadiosityAt(s, uv.x, uv.y);
        Rgb gathered;
        const std::uint32_t first = plan_.offsets[leaf], last = plan_.offsets[leaf + 1];
        const double share = plan_.total_strength[leaf] > 0
                                 ? double(settings_.shadow_rays) / plan_.total_strength[leaf]
                                 : 0;
        for (std::uint32_t k = first; k < last; ++k) {
            const Link& l = links.links()[plan_.strong[k]];
            const Polygon src = h.shape(l.source).ToPolygon();
            const Vec3 ns(h.shape(l.source).normal);
            const SourceCoupling from(system_.basis(), src, ns,
                                      system_.basis().CouplingOrder(surf.shape, src));
            double t[3];
            from.Transfer(p, n, system_.solution().B.data() + std::size_t(l.source) * stride, m, t);
            if (t[0] <= 0 && t[1] <= 0 && t[2] <= 0) continue;
            double v = l.visibility;
            if (plan_.strength[k] > 0) {
                const int n_rays = std::clamp(int(std::lround(share * plan_.strength[k])), 1, 64);
                v = PointVisibility(visibility_, p, n, src, ns, n_rays, rng);
                counts.rays += std::uint64_t(n_rays);
            }
            ++counts.links;
            gathered += Rgb(float(t[0]), float(t[1]), float(t[2])) * float(v);
        }
        b += system_.Reflectance(s) * gathered;
        if (leaf_out) *leaf_out = leaf;
        return b * float(1.0 / std::numbers::pi);
    }

    // Radiance leaving point p of surface s toward unit direction `wo`, `depth` reflections of
    // sharp lobes away from the eye.
    Rgb Shade(std::uint32_t s, const Vec3& p, const Vec3& wo, int depth, Rng& rng,
              GatherCounts& counts) const {
        NodeId leaf = 0;
        Rgb radiance = Diffuse(s, p, rng, counts, &leaf);
        if (!glossy_.IsGlossy(s)) return radiance;
        if (glossy_.IsSharp(s) && depth < std::min(settings_.specular_depth, kMaxSpecularDepth))
            return radiance + TraceSharpLobe(s, leaf, p, wo, depth, rng, counts);
        std::uint64_t cast = 0;
        radiance += glossy_.Radiance(s, leaf, p, wo, rng, &cast);
        counts.rays += cast;
        return radiance;
    }

    // The sharp lobe of surface s at p (leaf `leaf`) toward wo, ∫ f_g L cosθ dω, in two
    // parts that split the directions: toward emitters small enough for GlossyGather to
    // resolve the lobe over them, its integration over their points (it samples the light);
    // elsewhere the lobe's own sampling, L from Shade() at what each drawn direction hits.
    Rgb TraceSharpLobe(std::uint32_t s, NodeId leaf, const Vec3& p, const Vec3& wo, int depth,
                       Rng& rng, GatherCounts& counts) const {
        const Brdf& brdf = glossy_.brdf(s);
        const Frame frame = glossy_.FrameAt(s, p);
        const Vec3 wo_local = frame.ToLocal(wo);
        if (!(wo_local.z > 0)) return {};
        // One list per reflection depth (at most kMaxSpecularDepth): the Shade() calls below
        // recurse into this function one level deeper.
        thread_local std::vector<std::uint32_t> lists[kMaxSpecularDepth + 1];
        std::vector<std::uint32_t>& integrated = lists[depth];
        integrated.clear();
        std::uint64_t cast = 0;
        const Rgb direct = glossy_.Radiance(s, leaf, p, wo, rng, &cast, &integrated);
        counts.rays += cast;
        const Scene& scene = system_.scene();
        auto integrated_surface = [&](std::uint32_t hit) {
            const int twin = scene.surfaces[hit].twin;
            for (std::uint32_t e : integrated)
                if (e == hit || int(e) == twin) return true;
            return false;
        };
        const int draws = depth == 0 ? SharpLobeDraws(brdf.LobeWidth()) : 1;
        const int grid = int(std::ceil(std::sqrt(double(draws))));
        Rgb sum;
        for (int k = 0; k < draws; ++k) {
            const double u1 = (k % grid + rng.Uniform()) / grid;
            const double u2 = (k / grid + rng.Uniform()) / grid;
            const BrdfSample bs = brdf.SampleGlossyLobe(wo_local, u1, std::min(u2, 0.999999));
            if (!bs.Valid()) continue;
            const Vec3 dir = frame.FromLocal(bs.wi);
            if (!(Dot(scene.surfaces[s].normal, dir) > 0)) continue;  // below the geometry
            std::uint32_t hit = 0;
            Vec3 point;
            double distance = 0;
            ++counts.rays;
            if (!TraceFromSurface(scene, visibility_, p, dir, s, ray_offset_, &hit, &point,
                                  &distance) ||
                integrated_surface(hit))
                continue;
            const Rgb l = Shade(hit, point, -dir, depth + 1, rng, counts);
            sum += bs.f * l * float(bs.wi.z / bs.pdf);
        }
        return direct + sum / float(draws);
    }

    const RadiositySystem& system_;
    const Visibility& visibility_;
    const FinalGatherSettings settings_;
    const GatherPlan plan_;
    const SolutionField weak_;
    const GlossyGather glossy_;
    const double ray_offset_;
};

PointGather::PointGather(const RadiositySystem& system, const Visibility& visibility,
                         const FinalGatherSettings& settings)
    : impl_(std::make_unique<Impl>(system, visibility, settings)) {}

PointGather::~PointGather() = default;

Rgb PointGather::Shade(std::uint32_t surface, const Vec3& p, const Vec3& wo, Rng& rng,
                       GatherCounts& counts) const {
    return impl_->Shade(surface, p, wo, 0, rng, counts);
}

Rgb PointGather::Diffuse(std::uint32_t surface, const Vec3& p, Rng& rng,
                         GatherCounts& counts) const {
    return impl_->Diffuse(surface, p, rng, counts);
}

}  // namespace wavelux
