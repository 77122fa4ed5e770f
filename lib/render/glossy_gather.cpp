#include "render/glossy_gather.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bsdf/lobe_resolution.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/node_module.h"
#include "system/radiosity_system.h"
#include "util/math.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

constexpr int kMaxGrid = 6;
constexpr double kSkippedFraction = 0.002;

// The direction within angle `radius` of unit `dir` that is closest to unit `target`.
Vec3 ClosestInCone(const Vec3& dir, const Vec3& target, double radius) {
    const double cos_a = std::clamp(Dot(dir, target), -1.0, 1.0);
    const double a = std::acos(cos_a);
    if (a <= radius) return target;
    const Vec3 perp = target - dir * cos_a;
    const double len = Length(perp);
    if (!(len > 1e-12)) return dir;
    return dir * std::cos(radius) + perp * (std::sin(radius) / len);
}

}  // namespace

GlossyGather::GlossyGather(const RadiositySystem& system, const Visibility& visibility,
                           int directional_resolution)
    : system_(system), visibility_(visibility), field_(std::make_unique<SolutionField>(system)) {
    const Scene& scene = system.scene();
    for (const Surface& s : scene.surfaces) {
        const Material& m = scene.materials[s.material];
        brdf_.push_back(Brdf::FromMaterial(m));
        frame_.push_back(ShadingFrame(s.normal, m));
        emitter_.push_back(m.IsEmitter() ? 1 : 0);
        surface_centre_.push_back(s.shape.Centroid());
        const Brdf& b = brdf_.back();
        glossy_.push_back(b.IsDiffuse()                                        ? 0
                          : IsSharpLobe(b.LobeWidth(), directional_resolution) ? 2
                                                                               : 1);
    }
    const Hierarchy& h = system.hierarchy();
    centre_.resize(h.size());
    for (NodeId n = 0; n < h.size(); ++n)
        if (h.IsElement(n)) centre_[n] = h.shape(n).ToPolygon().Centroid();
}

GlossyGather::~GlossyGather() = default;

Frame GlossyGather::FrameAt(std::uint32_t surface, const Vec3& y) const {
    const Scene& scene = system_.scene();
    const Surface& s = scene.surfaces[surface];
    if (s.shading_normals < 0) return frame_[surface];
    return ShadingFrame(scene.ShadingNormalAt(surface, y), scene.materials[s.material]);
}

Rgb GlossyGather::Radiance(std::uint32_t surface, NodeId leaf, const Vec3& y, const Vec3& wo,
                           Rng& rng, std::uint64_t* rays,
                           std::vector<std::uint32_t>* emitters_here) const {
    const Brdf& brdf = brdf_[surface];
    const Frame frame = FrameAt(surface, y);
    const Vec3 wo_local = frame.ToLocal(wo);
    if (!(wo_local.z > 0)) return {};
    const Hierarchy& h = system_.hierarchy();
    const Scene& scene = system_.scene();
    const Vec3 ny = frame.n, ng = scene.surfaces[surface].normal;
    const Vec3 mirror = ny * (2 * Dot(wo, ny)) - wo;
    const double lobe = brdf.LobeWidth();

    // Every element source linked to the leaf or an ancestor, with its bound.
    struct Entry {
        NodeId source;
        double bound;
        double radius;
    };
    thread_local std::vector<Entry> entries;
    entries.clear();
    double total = 0;
    // Light a module lumps into one direction per link (cluster links) is reflected as it
    // arrives, without re-integration: links from clusters into the element or its ancestors,
    // and what the clusters above the surface pass down to it.
    Rgb lumped;
    thread_local std::vector<IncomingIrradiance> arriving;
    arriving.clear();
    // A sharp lobe: only the emitters whose angular size the source grid resolves the lobe
    // over; the tracer sees the rest, lumped light included.
    const bool sharp = emitters_here != nullptr;
    auto integrated_here = [&](std::uint32_t qs) {
        if (!sharp) return true;
        if (!emitter_[qs]) return false;
        const double r2 = LengthSquared(surface_centre_[qs] - y);
        const double radius = std::sqrt(scene.surfaces[qs].area / std::max(r2, 1e-30));
        return 2 * radius <= kMaxGrid * lobe;
    };
    auto reflect_lumped = [&](const IncomingIrradiance& a) {
        if (sharp) return;
        const Vec3 wi = frame.ToLocal(a.toward_source);
        if (wi.z > 0) lumped += brdf.EvaluateGlossy(wi, wo_local) * a.irradiance;
    };
    const Link* base = system_.links().links().data();
    const DirectionalRadiance* directional = system_.directional();
    // The directional radiance source q sends toward direction `d` beyond B/π.
    auto outgoing = [&](NodeId q, const Vec3& d) {
        return directional ? directional->OutgoingRadiance(system_, q, d) : Rgb{};
    };
    for (NodeId node = leaf; node != kNoNode && h.IsElement(node); node = h.node(node).parent) {
        for (const Link& l : system_.links().Into(node)) {
            if (!h.IsElement(l.source)) {
                IncomingIrradiance a;
                if (system_.transport(l.kind).Irradiance(system_, std::size_t(&l - base), &a))
                    reflect_lumped(a);
                continue;
            }
            const std::uint32_t qs = h.Surface(l.source);
            if (qs == surface || !integrated_here(qs)) continue;
            if (sharp &&
                std::find(emitters_here->begin(), emitters_here->end(), qs) == emitters_here->end())
                emitters_here->push_back(qs);
            const Vec3 d = centre_[l.source] - y;
            const double r2 = LengthSquared(d);
            if (!(r2 > 0)) continue;
            const double area = h.node(l.source).area;
            const double radius = std::min(std::numbers::pi, std::sqrt(area / r2));
            const Vec3 dir = d / std::sqrt(r2);
            const Vec3 best = ClosestInCone(dir, mirror, radius);
            Vec3 best_local = frame.ToLocal(best);
            best_local.z = std::max(best_local.z, 1e-4);
            const double f = brdf.EvaluateGlossy(Normalize(best_local), wo_local).Max();
            const Rgb l_max =
                system_.solution().Average(l.source) * float(kInvPi) + outgoing(l.source, -dir);
            const double omega = std::min(2 * std::numbers::pi, area / r2);
            const double bound = f * omega * l_max.Max();
            if (!(bound > 0)) continue;
            entries.push_back({l.source, bound, radius});
            total += bound;
        }
    }
    if (const NodeModule* nodes = sharp ? nullptr : system_.node_module()) {
        nodes->DirectionalIrradiance(system_, surface, arriving);
        for (const IncomingIrradiance& a : arriving) reflect_lumped(a);
    }
    if (!(total > 0)) return lumped;
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.bound < b.bound; });
    std::size_t first = 0;
    for (double skipped = 0; first < entries.size(); ++first) {
        if (skipped + entries[first].bound > kSkippedFraction * total) break;
        skipped += entries[first].bound;
    }

    Rgb sum;
    thread_local std::vector<Segment> segments;
    thread_local std::vector<Rgb> values;
    thread_local std::vector<std::uint8_t> visible;
    segments.clear();
    values.clear();
    for (std::size_t e = first; e < entries.size(); ++e) {
        const NodeId q = entries[e].source;
        const std::uint32_t qs = h.Surface(q);
        const Surface& qsurf = scene.surfaces[qs];
        const Polygon poly = h.shape(q).ToPolygon();
        const Vec3 nq(h.shape(q).normal);
        const int n = std::clamp(int(std::ceil(2 * entries[e].radius / lobe)), 1, kMaxGrid);
        const double weight = h.node(q).area / double(n * n);
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                const double u = (i + rng.Uniform()) / n, v = (j + rng.Uniform()) / n;
                const Vec3 x = poly.Sample(u, std::min(v, 0.999999));
                const Vec3 d = x - y;
                const double r2 = LengthSquared(d);
                if (!(r2 > 0)) continue;
                const Vec3 dir = d / std::sqrt(r2);
                const double cy = Dot(ny, dir), cx = -Dot(nq, dir);
                if (!(cy > 0) || !(cx > 0) || !(Dot(ng, dir) > 0)) continue;
                const Rgb f = brdf.EvaluateGlossy(frame.ToLocal(dir), wo_local);
                if (f.IsBlack()) continue;
                const Vec2 uv = qsurf.shape.ParameterOf(x);
                const Rgb lq =
                    field_->RadiosityAt(qs, uv.x, uv.y) * float(kInvPi) + outgoing(q, -dir);
                values.push_back(f * lq * float(cy * cx / r2 * weight));
                segments.push_back({Vec3f(y), Vec3f(x)});
            }
        }
    }
    visible.resize(segments.size());
    if (!segments.empty()) visibility_.VisibleBatch(segments, visible);
    *rays += segments.size();
    for (std::size_t k = 0; k < segments.size(); ++k)
        if (visible[k]) sum += values[k];
    return sum + lumped;
}

}  // namespace wavelux
