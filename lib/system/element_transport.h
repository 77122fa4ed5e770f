#pragma once
// ElementTransport: the core's element ← element link transport (LinkKind::Surface), the
// seed chapter's Galerkin coupling. Its record is the basis's M² × M² coupling block K,
// integrated at the basis's receiver quadrature points with the visible fraction of the source
// from each point's cell (kernel-weighted shadow rays), so shadows that vary across the
// receiver are integrated rather than averaged; Gather adds E_r += K · B_s. Modules whose
// links join two elements (glossy radiance) derive from it and extend its record.

#include <memory>

#include "system/link_transport.h"

namespace wavelux {

class LinkAdjoint;
struct ImportanceField;

class ElementTransport : public LinkTransport {
  public:
    LinkKind kind() const override { return LinkKind::Surface; }
    std::size_t RecordSize() const override { return block_size_; }

    // True when part of each element lies strictly in front of the other's plane (so
    // back-to-back and coplanar pairs are excluded).
    bool CanExchange(const RadiositySystem& system, NodeId receiver, NodeId source) const override;
    float EstimateVisibility(const RadiositySystem& system, const Visibility& visibility,
                             NodeId receiver, NodeId source, int rays, std::uint64_t seed,
                             LinkSampling& sampling) const override;
    // Writes the basis coupling block into the first M² floats of `record`.
    void Couple(const RadiositySystem& system, NodeId receiver, NodeId source, float visibility,
                const LinkSampling& sampling, std::span<float> record) const override;
    // Occluded links from emitters are kept for the final gather to re-test per pixel, so a
    // penumbra is not cut off at the element whose rays all happened to be blocked.
    bool KeepsOccluded(const RadiositySystem& system, NodeId receiver,
                       NodeId source) const override;
    void Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                std::span<float> gathered) const override;
    // The block's constant coefficient: the form factor from receiver to source.
    double UnitCoupling(const RadiositySystem& system, std::size_t index) const override;

    // The adjoint of this transport's links for one importance solve (ρ_d ψ of the receiver
    // back to the source's B; under `field.first_bounce` also a glossy receiver's lobe toward
    // the eye it is seen from).
    std::unique_ptr<LinkAdjoint> MakeElementAdjoint(const RadiositySystem& system,
                                                    ImportanceField& field) const;

    // For RadiositySystem: the basis block size M² (set once at construction).
    explicit ElementTransport(std::size_t block_size) : block_size_(block_size) {}

  private:
    std::size_t block_size_;
};

}  // namespace wavelux
