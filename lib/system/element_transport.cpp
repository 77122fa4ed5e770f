#include "system/element_transport.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numbers>

#include "bsdf/brdf.h"
#include "scene/scene.h"
#include "system/importance_field.h"
#include "system/module.h"
#include "system/radiosity_system.h"
#include "visibility/element_visibility.h"

namespace wavelux {

bool ElementTransport::CanExchange(const RadiositySystem& system, NodeId receiver,
                                   NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    const ElementShape& r = h.shape(receiver);
    const ElementShape& s = h.shape(source);
    auto any_in_front = [](const ElementShape& plane, const ElementShape& pts) {
        const Vec3 n(plane.normal), o(plane.v[0]);
        double size = 0;
        for (int i = 1; i < plane.count; ++i) size = std::max(size, Length(Vec3(plane.v[i]) - o));
        for (int i = 1; i < pts.count; ++i)
            size = std::max(size, Length(Vec3(pts.v[i]) - Vec3(pts.v[0])));
        const double tol = 1e-6 * size;
        for (int i = 0; i < pts.count; ++i)
            if (Dot(Vec3(pts.v[i]) - o, n) > tol) return true;
        return false;
    };
    return any_in_front(r, s) && any_in_front(s, r);
}

float ElementTransport::EstimateVisibility(const RadiositySystem& system,
                                           const Visibility& visibility, NodeId receiver,
                                           NodeId source, int rays, std::uint64_t seed,
                                           LinkSampling& sampling) const {
    const Hierarchy& h = system.hierarchy();
    const Polygon rp = h.shape(receiver).ToPolygon();
    const Polygon sp = h.shape(source).ToPolygon();
    const int order = system.basis().CouplingOrder(rp, sp);
    sampling.points.clear();
    AppendPolygonRule(rp, order, sampling.points);
    sampling.fractions.resize(sampling.points.size());
    sampling.rays = std::uint64_t(
        EstimateCellVisibility(visibility, rp, order, sp, rays, seed, sampling.fractions));
    double wsum = 0, vsum = 0;
    for (std::size_t q = 0; q < sampling.points.size(); ++q) {
        wsum += sampling.points[q].w;
        vsum += sampling.points[q].w * sampling.fractions[q];
    }
    return float(wsum > 0 ? vsum / wsum : 0.0);
}

void ElementTransport::Couple(const RadiositySystem& system, NodeId receiver, NodeId source,
                              float visibility, const LinkSampling& sampling,
                              std::span<float> record) const {
    (void)visibility;  // integrated per receiver point from sampling.fractions
    const Hierarchy& h = system.hierarchy();
    system.basis().Coupling(h.shape(receiver).ToPolygon(), Vec3(h.shape(receiver).normal),
                            h.shape(source).ToPolygon(), Vec3(h.shape(source).normal),
                            sampling.points, sampling.fractions, record.first(block_size_));
}

bool ElementTransport::KeepsOccluded(const RadiositySystem& system, NodeId receiver,
                                     NodeId source) const {
    (void)receiver;
    return system.EmittedRadiosity(system.hierarchy().Surface(source)).Max() > 0;
}

void ElementTransport::Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                              std::span<float> gathered) const {
    const Solution& sol = system.solution();
    const int m = sol.basis_size;
    const LinkStore& store = system.links();
    for (const Link& link : std::span<const Link>(store.links()).subspan(first, count)) {
        const std::span<const float> k = store.Block(link, std::size_t(m * m));
        for (int c = 0; c < 3; ++c) {
            const std::span<const float> bs = sol.Bc(link.source, c);
            for (int i = 0; i < m; ++i) {
                float acc = 0;
                for (int j = 0; j < m; ++j) acc += k[std::size_t(i * m + j)] * bs[std::size_t(j)];
                gathered[std::size_t(c * m + i)] += acc;
            }
        }
    }
}

double ElementTransport::UnitCoupling(const RadiositySystem& system, std::size_t index) const {
    const Link& l = system.links().links()[index];
    return system.links().Block(l, 1)[0];
}

namespace {

// Transposed, a link r ← s passes ρ_d ψ_r (the importance r's B passes back per unit of
// irradiance) × K × A_r to the source's B, as a density over A_s. With glossy lobes only in the
// final gather, light r receives from direction d reaches the eye it is seen from with
// π f_g(d, ω_eye), so r's direct importance also passes back with that reflectance.
class ElementLinkAdjoint final : public LinkAdjoint {
  public:
    ElementLinkAdjoint(const RadiositySystem& system, const ImportanceField& field)
        : system_(system) {
        if (!field.first_bounce) return;
        const Scene& scene = system.scene();
        const Hierarchy& h = system.hierarchy();
        std::vector<Brdf> brdfs(scene.materials.size());
        for (std::size_t m = 0; m < brdfs.size(); ++m)
            brdfs[m] = Brdf::FromMaterial(scene.materials[m]);
        const std::vector<Link>& links = system.links().links();
        toward_eye_.assign(links.size(), -1.0f);
        tbb::parallel_for(std::size_t(0), links.size(), [&](std::size_t i) {
            const Link& l = links[i];
            if (l.kind != LinkKind::Surface || !(field.direct[l.receiver] > 0) ||
                !(LengthSquared(field.eye[l.receiver]) > 0))
                return;
            const Surface& surface = scene.surfaces[h.Surface(l.receiver)];
            const Brdf& brdf = brdfs[surface.material];
            if (brdf.IsDiffuse()) return;
            const Frame frame = ShadingFrame(surface.normal, scene.materials[surface.material]);
            const Vec3 d = Normalize(h.shape(l.source).ToPolygon().Centroid() -
                                     h.shape(l.receiver).ToPolygon().Centroid());
            const Vec3 wi = frame.ToLocal(d);
            const Vec3 wo = frame.ToLocal(Normalize(field.eye[l.receiver]));
            toward_eye_[i] = wi.z > 0 && wo.z > 0
                                 ? float(std::numbers::pi * brdf.EvaluateGlossy(wi, wo).Max())
                                 : 0.0f;
        });
    }

    void Transpose(std::size_t first, std::size_t count, ImportanceField& field) override {
        TransposeElementLinks(
            system_.links(), first, count, field,
            [&](std::size_t i, const Link& l) {
                return !toward_eye_.empty() && toward_eye_[i] >= 0
                           ? toward_eye_[i] *
                                 std::min(field.direct[l.receiver], field.psi[l.receiver])
                           : 0.0;
            },
            [](std::size_t, const Link&, double) {});
    }

  private:
    const RadiositySystem& system_;
    // Per link under field.first_bounce: π f_g(d, ω_eye) of a glossy receiver seen by the
    // camera (−1 elsewhere); empty otherwise.
    std::vector<float> toward_eye_;
};

}  // namespace

std::unique_ptr<LinkAdjoint> ElementTransport::MakeElementAdjoint(const RadiositySystem& system,
                                                                  ImportanceField& field) const {
    return std::make_unique<ElementLinkAdjoint>(system, field);
}

}  // namespace wavelux
