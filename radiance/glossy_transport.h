#pragma once
// GlossyTransport: directional radiance on glossy surfaces (ALGORITHMS §5), a module with two
// roles (system/module.h): the DirectionalRadiance of the system, and the link transport of
// LinkKind::Radiance, which extends the core's element transport to element pairs with a
// glossy end. Every element of a glossy surface keeps, besides the core's diffuse B, the glossy
// part L_g of its outgoing radiance as adaptive directional Haar cells (DirectionalCells) over
// its surface's grid; a link r ← s brings H = K·(B_s + π L_g,s(cell toward r)) and a glossy
// receiver reflects it through its tabulated lobe (BrdfTable). Clusters see the glossy surfaces
// through their intensity tables (GlossyClusterTables). docs/glossy.md describes the
// representation, transport, Ω-links, importance adjoint and oracle.

#include <cstdint>
#include <memory>
#include <vector>

#include "bsdf/brdf.h"
#include "radiance/brdf_table.h"
#include "radiance/directional_cells.h"
#include "radiance/glossy_cluster_tables.h"
#include "radiance/glossy_settings.h"
#include "system/directional_radiance.h"
#include "system/element_transport.h"
#include "system/module.h"

namespace wavelux {

class GlossyTransport final : public Module, public DirectionalRadiance, public ElementTransport {
  public:
    // Attaches a GlossyTransport to `system` and returns it. Throws SettingsError when the
    // basis is not Haar, the scene is flatland, or no surface is glossy.
    static GlossyTransport& Attach(RadiositySystem& system, const GlossySettings& settings = {});

    // Module
    std::string_view name() const override { return "glossy radiance"; }
    const LinkTransport* link_transport() const override { return this; }
    const DirectionalRadiance* directional_radiance() const override { return this; }
    void BeginGather(const RadiositySystem& system) override;
    double Pull(RadiositySystem& system) override;
    std::size_t RefineRepresentation(RadiositySystem& system, double eps, ErrorNorm norm,
                                     const ImportanceWeights* importance) override;
    void ResetToEmission(RadiositySystem& system) override;
    // The exact transpose of the transport (glossy_adjoint.cpp).
    std::unique_ptr<ModuleAdjoint> MakeAdjoint(const RadiositySystem& system,
                                               ImportanceField& field) const override;
    std::size_t MemoryBytes() const override;

    // LinkTransport (element ← element links with a glossy end)
    LinkKind kind() const override { return LinkKind::Radiance; }
    bool ClaimsElementPair(const RadiositySystem& system, NodeId receiver,
                           NodeId source) const override;
    std::unique_ptr<Oracle> MakeOracle(const Oracle& element_oracle, ErrorNorm norm) const override;
    std::size_t RecordSize() const override { return kRecordSize; }
    void Couple(const RadiositySystem& system, NodeId receiver, NodeId source, float visibility,
                const LinkSampling& sampling, std::span<float> record) const override;
    void Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                std::span<float> gathered) const override;

    // DirectionalRadiance
    bool IsDirectional(std::uint32_t surface) const override { return IsGlossy(surface); }
    void ReceiveDirectional(const RadiositySystem& system, NodeId element,
                            const Vec3& toward_source, const Rgb& irradiance) const override;
    Rgb OutgoingRadiance(const RadiositySystem& system, NodeId node,
                         const Vec3& direction) const override;
    float MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const override;
    Rgb DirectionalIntensity(const RadiositySystem& system, NodeId node,
                             const Vec3& direction) const override;
    double DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                  double angular_size) const override;
    Rgb DirectionalAlbedo(const RadiositySystem& system, NodeId node) const override;

    // --- queries ----------------------------------------------------------------------------
    bool IsGlossy(std::uint32_t surface) const { return surfaces_[surface].resolution > 0; }
    int Resolution(std::uint32_t surface) const { return surfaces_[surface].resolution; }
    // True when the surface's lobe is sharp (bsdf/lobe_resolution.h).
    bool IsSharp(std::uint32_t surface) const { return surfaces_[surface].sharp; }
    const Brdf& brdf(std::uint32_t surface) const { return surfaces_[surface].brdf; }
    // Directional bin (row-major on the surface's grid) of world direction `direction`
    // leaving `surface`, or −1 below it.
    int Bin(std::uint32_t surface, const Vec3& direction) const;
    // Directional cells of glossy element `node` (0 when not glossy) and over all elements.
    std::size_t CellCount(NodeId node) const;
    // Bins of the surface grid in the cell of glossy element `node` holding world direction
    // `direction` (1 at the finest level; 0 below the surface or when not glossy).
    int CellBins(const RadiositySystem& system, NodeId node, const Vec3& direction) const;
    // The value of that cell: what the links leaving `node` carry toward `direction`
    // (OutgoingRadiance() of a leaf is the exact full-grid value instead).
    Rgb CellRadiance(const RadiositySystem& system, NodeId node, const Vec3& direction) const;
    std::size_t cell_count() const { return cells_.cell_count(); }
    // Largest glossy radiance channel over the bins of `node` (0 when not glossy).
    float MaxRadiance(NodeId node) const;
    // π × the glossy lobe's largest value (its peak "reflectance"), largest channel. A sharp
    // lobe's is that of a lobe as wide as the finest grid resolves, reflecting as much.
    double PeakReflectance(std::uint32_t surface) const { return surfaces_[surface].peak; }
    // What the oracle scales a surface's radiance by: PeakReflectance() over π × the table's
    // peak for a sharp lobe (whose bins hold it blurred only to a bin's width), 1 otherwise.
    double OracleRadianceScale(std::uint32_t surface) const {
        return surfaces_[surface].oracle_scale;
    }
    // The glossy lobe's angular width (Brdf::LobeWidth()), radians.
    double LobeWidth(std::uint32_t surface) const { return surfaces_[surface].lobe_width; }
    // Hemispherical average (1/2π)∫ L_g dω of the glossy radiance of `node`.
    Rgb AverageRadiance(const RadiositySystem& system, NodeId node) const;
    // The glossy radiosity ∫ L_g cosθ dω of `node`: the power per area its lobe reflects.
    Rgb ReflectedRadiosity(const RadiositySystem& system, NodeId node) const;
    std::size_t coefficient_count() const {
        return cells_.coefficient_count() + clusters_.coefficient_count();
    }
    // Module nodes (clusters) with a glossy radiant intensity table.
    std::size_t cluster_table_count() const { return clusters_.table_count(); }

  private:
    class Adjoint;
    // K, the receiver's incoming rows toward the source (PackIncomingRows(), 3), the source's
    // Morton code toward the receiver and the quadtree level of the source cells the link
    // reads (LinkCells()).
    static constexpr std::size_t kRecordSize = 6;
    static constexpr std::uint32_t kNoSlot = DirectionalCells::kNoSlot;

    explicit GlossyTransport(const RadiositySystem& system, const GlossySettings& settings);
    // The Morton range [begin, end) of source cells link record `rec` reads: the aligned
    // block of 4^level codes holding its code. false when the source sends nothing toward it.
    static bool LinkCells(std::span<const float> rec, std::uint32_t* begin, std::uint32_t* end);
    // Gather() of one link.
    void GatherOne(const RadiositySystem& system, std::size_t index,
                   std::span<float> gathered) const;
    // Slots for the elements added since the last call.
    void SyncSlots(const RadiositySystem& system);
    // The input surfaces that are glossy, as their root nodes.
    std::vector<NodeId> GlossyRoots() const;
    // Adds `irradiance` arriving from world direction `toward_source` to slot `slot`'s
    // incoming rows.
    void AddIncoming(const GlossySurface& sd, std::uint32_t slot, const Vec3& toward_source,
                     const Rgb& irradiance) const;
    // Depth-first over the glossy tree of surface root `root`: every node's radiance on the
    // full grid (the gathered radiance of it and its ancestors at a leaf, the area-weighted
    // mean of its children's above), handed to visit(slot, node, fine, leaf) after its
    // children's. The scratch rows are thread_local: `visit` must not start TBB work (a task
    // stolen onto this thread would reuse them).
    template <typename Visit>
    void ForEachFineRadiance(const RadiositySystem& system, NodeId root, Visit&& visit) const;
    // Σ_bins weight[bin] · L_g of `node`.
    Rgb Weighted(const RadiositySystem& system, NodeId node,
                 const std::vector<float> BrdfTable::*weights) const;

    std::vector<std::unique_ptr<BrdfTable>> tables_;  // one per glossy material
    std::vector<GlossySurface> surfaces_;             // per input surface
    DirectionalCells cells_;                          // the solution L_g, per glossy element
    std::vector<std::size_t> offset_;      // per slot: first float in gathered_/incoming_
    std::vector<float> gathered_;          // per slot: bins × 3, glossy radiance gathered
    mutable std::vector<float> incoming_;  // per slot: bins × 3, irradiance by incoming bin
    std::vector<float> max_;               // per slot: largest bin value at or below the node
    bool gathering_ = false;
    bool adaptive_ = true;
    int start_resolution_ = 4;
    GlossyClusterTables clusters_;  // Ω-links
};

}  // namespace wavelux
