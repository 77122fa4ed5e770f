#pragma once
// ImportanceField: the importance solve's state at element ends during one adjoint sweep
// (render/importance.h), which link adjoints read at receivers and write at sources. An
// element's importance density ψ (per unit area) is such that the camera measures a radiosity
// B as Σ_leaves A ψ_direct B; B passes importance on with its diffuse reflectance ρ_d.

#include <cstdint>
#include <span>

#include "geometry/vec.h"
#include "hierarchy/hierarchy.h"
#include "link/link.h"

namespace wavelux {

class DirectionalAdjoint;

struct ImportanceField {
    const Hierarchy* hierarchy = nullptr;
    // Per input surface: the reflectance (largest channel, below 1) with which B passes
    // importance on.
    std::span<const float> pass;
    std::span<const double> psi;     // per node: density of B from the last sweep
    std::span<const double> direct;  // per node: density seen directly by the camera
    std::span<const Vec3> eye;       // per node: Σ direct density × unit direction to the eye
    std::span<double> gathered;      // per node: density links deposit on B this sweep
    // The directional module's adjoint (glossy elements), or null.
    DirectionalAdjoint* directional = nullptr;
    // Glossy lobes reflect only in the final gather (no directional module): a glossy
    // element's direct importance also passes back through its lobe toward the eye (the
    // first bounce's directional adjoint), which the element transport's adjoint adds.
    bool first_bounce = false;

    // Importance element `element` passes back per unit of irradiance through its B.
    double Reflected(NodeId element) const {
        return double(pass[hierarchy->Surface(element)]) * psi[element];
    }
    // `importance` on the radiosity of element `element` (as a density over its area).
    void Deposit(NodeId element, double importance) {
        const double area = hierarchy->node(element).area;
        if (area > 0) gathered[element] += importance / area;
    }
};

// The transpose of element ← element links whose unit coupling K is their record's first float
// (the basis block's constant term): for each of links[first, first + count) with K > 0,
// importance = K A_r (ρ_d ψ_r + receiver(i, link)) goes to the source's B and to
// source(i, link, importance), the transport's own additions at either end.
template <typename Receiver, typename Source>
void TransposeElementLinks(const LinkStore& store, std::size_t first, std::size_t count,
                           ImportanceField& field, Receiver&& receiver, Source&& source) {
    const Hierarchy& h = *field.hierarchy;
    for (std::size_t i = first; i < first + count; ++i) {
        const Link& l = store.links()[i];
        const float coupling = store.Block(l, 1)[0];
        if (!(coupling > 0) || l.receiver == l.source) continue;
        const double v = field.Reflected(l.receiver) + receiver(i, l);
        const double importance = coupling * h.node(l.receiver).area * v;
        field.Deposit(l.source, importance);
        source(i, l, importance);
    }
}

}  // namespace wavelux
