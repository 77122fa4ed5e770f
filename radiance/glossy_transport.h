#pragma once
// GlossyTransport: directional radiance on glossy surfaces (ALGORITHMS §5), plugged into the
// core refiner and solver as a TransportExtension.
//
// Representation. Every element of a glossy input surface carries, besides the core's diffuse
// radiosity B, the glossy part of its outgoing radiance L_g(ω) over Christensen's hemisphere
// square (bsdf/hemisphere_map.h) in the surface's shading frame, as a truncated 2D Haar tree:
// piecewise constant on the leaf cells of a quadtree over the square (a cell splits into its
// four quarters, the non-standard 2D Haar step: one scaling and three wavelet coefficients).
// The finest cell is a bin of the surface's N × N grid, whose resolution N (a power of two)
// follows the lobe: bins about half the lobe's width, between `min_resolution` and
// `max_resolution`. Each element starts from a uniform `start_resolution`² grid of cells and,
// after each multigrid pass (RefineRepresentation()), splits every cell whose truncation error
// in the solution just found, as a radiosity,
//     π · max_bins∈cell max_channel |L_g(bin) − L̄_g(cell)|,
// normalized like the oracle's link errors and weighted by the largest importance of the
// cell's directions (ImportanceWeights::directional), exceeds the pass's ε:
// cells are fine around highlights and coarse where the radiance is smooth or dark, per
// element (cells only split, never merge). With clusters, surface roots keep the full grid
// (their radiance feeds the clusters' intensity tables) and their children start again from
// the start grid. Space is refined by the core's quadtree and the link oracle, so the 4D radiance
// basis is the product of a spatial and a directional Haar tree, each refined on its own
// criterion, rather than Christensen's joint 16-child split of a 4D node (a documented
// deviation). Cells are kept in Morton order of the N × N bins; a cell is the Morton range from
// its start to the next cell's. Diffuse surfaces keep the scalar B.
//
// Transport. The module claims every element link with a glossy end. Its record is the Haar
// coupling K = F·V of the link followed by the centre direction d (receiver → source) and the
// Morton code of the source's bin toward the receiver (its cell is looked up at gather time).
// Across a link r ← s the source sends radiance L_s = B_s/π + L_g,s(cell(−d)); the receiver gathers
// irradiance H = K·π·L_s (its diffuse part B_r = B_e + ρ_d H is the core's) and, when glossy,
// glossy radiance
//     L_g,r(k) += f_g(d, ω_k) · H         for every outgoing bin k,
// with f_g from a sparse table per surface (bins × bins × RGB, each row dropping its smallest
// entries up to 0.1% of the row's reflected power, none above 1% of its largest value): rows
// at the incoming bins' centre directions, interpolated bilinearly to d; each outgoing entry
// averaged over 2 × 2 directions of its bin. Gather bins the irradiance by incoming direction and
// Pull() applies the table once per receiver, on the full N × N grid. Push-pull: gathered glossy
// radiance is pushed down unchanged and pulled up area-weighted, as the Haar scaling coefficients
// of B are, on the full grid; each node then keeps the Haar projection of the result on its cells
// (the ∫cosθ dω-weighted mean per cell, so the reflected power is kept exactly).
//
// Glossy clusters (Ω-links). With clustering attached, each cluster above a glossy surface
// keeps the glossy part of its surfaces' radiant intensity, I_g(ω) = Σ_j A_j cosθ_j L_g,j(ω),
// piecewise constant on two hemisphere squares over the world sphere (z ≥ 0, z < 0; M × M
// bins each): every surface root's bins are projected onto them (energy-conserving, each bin
// split into 2 × 2 directions) and the tables summed up the cluster tree after each Pull.
// Cluster links read it through DirectionalIntensity(); light cluster links bring to glossy
// receivers arrives through ReceiveDirectional() (element receivers) and the clustering
// module's DirectionalIrradiance() (cluster receivers above a surface root), binned by
// direction like the module's own links. The cluster oracle adds DirectionalReflectance() (the
// peak reflectance as far as the lobe is narrower than the link's spread) at glossy receivers.
//
// Importance (MakeDirectionalAdjoint()): the exact transpose of the above for the importance
// solve (render/importance.h). A glossy element's importance is a density per bin; light
// arriving from direction d passes back Σ_k π f_g(d, ω_k) ψ(k) through the same table rows and
// bilinear weights, a link reading a source cell passes its importance to the cell's bins by
// their ∫cosθ dω, and the push-pull is the forward one transposed. Cluster links to and from
// a glossy element follow their own direction; what clusters collect from or deliver to the
// glossy surfaces below them is spread over their directions by ∫cosθ dω (a proxy).
//
// Oracle. Claimed links are judged by the element oracle (which weighs their light with the
// receiver's lobe albedo, DirectionalAlbedo(), and the source's radiance toward the receiver,
// through RadiositySystem::LinkBrightness()) and by a glossy bound
//     π f_peak,r · (B_s + π L̂_g,s) · F̂ · min(1, Θ / w_r)
// (+ the same for a glossy source's lobe), F̂ = A_s/(π d²), Θ the angular size of the pair and
// w the lobe width: the error of treating the BRDF as constant across the link.

#include <cstdint>
#include <memory>
#include <vector>

#include "bsdf/brdf.h"
#include "solver/transport_extension.h"

namespace wavelux {

struct GlossySettings {
    int min_resolution = 8;   // directional bins per side, a power of two
    int max_resolution = 32;  // a power of two ≥ min_resolution
    // Bins per side of each of the two hemisphere squares (world z ≥ 0 and z < 0) on which a
    // cluster keeps its glossy radiant intensity (Ω-links), a power of two.
    int cluster_resolution = 16;
    // Directional adaptivity: elements start from start_resolution² cells (a power of two,
    // capped at the surface's resolution) and split cells where the solution needs them;
    // false keeps every element at its surface's full grid.
    bool adaptive = true;
    int start_resolution = 4;
};

class GlossyTransport final : public TransportExtension {
  public:
    // Attaches a GlossyTransport to `system` and returns it. Throws SettingsError when the
    // basis is not Haar, the scene is flatland, or no surface is glossy.
    static GlossyTransport& Attach(RadiositySystem& system, const GlossySettings& settings = {});

    std::string_view name() const override { return "glossy radiance"; }
    LinkKind link_kind() const override { return LinkKind::Radiance; }

    bool ClaimsElementLink(const RadiositySystem& system, NodeId receiver,
                           NodeId source) const override;
    std::unique_ptr<Oracle> WrapOracle(std::unique_ptr<Oracle> element_oracle,
                                       ErrorNorm norm) const override;
    bool CanExchange(const RadiositySystem&, NodeId, NodeId) const override { return true; }
    float EstimateVisibility(const RadiositySystem&, const Visibility&, NodeId, NodeId, int,
                             std::uint64_t, std::uint64_t*) const override {
        return 1;  // only element links are claimed: the core measures their visibility
    }
    std::size_t RecordSize() const override { return kRecordSize; }
    void Coupling(const RadiositySystem& system, NodeId receiver, NodeId source, float visibility,
                  std::span<float> record) const override;

    void BeginGather(const RadiositySystem& system) override;
    void Gather(const RadiositySystem& system, std::size_t link_index,
                std::span<float> gathered) const override;
    void ReceiveDirectional(const RadiositySystem& system, NodeId element,
                            const Vec3& toward_source, const Rgb& irradiance) const override;
    double Pull(RadiositySystem& system) override;
    std::size_t RefineRepresentation(RadiositySystem& system, double eps, ErrorNorm norm,
                                     const ImportanceOracle* importance) override;
    void ResetToEmission(RadiositySystem& system) override;
    bool HasDirectionalRadiance() const override { return true; }
    Rgb OutgoingRadiance(const RadiositySystem& system, NodeId node,
                         const Vec3& direction) const override;
    float MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const override;
    Rgb DirectionalIntensity(const RadiositySystem& system, NodeId node,
                             const Vec3& direction) const override;
    double DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                  double angular_size) const override;
    Rgb DirectionalAlbedo(const RadiositySystem& system, NodeId node) const override;
    std::unique_ptr<DirectionalAdjoint> MakeDirectionalAdjoint(
        const RadiositySystem& system) const override;
    std::size_t MemoryBytes() const override;

    // --- queries ----------------------------------------------------------------------------
    bool IsGlossy(std::uint32_t surface) const { return surfaces_[surface].resolution > 0; }
    int Resolution(std::uint32_t surface) const { return surfaces_[surface].resolution; }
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
    std::size_t cell_count() const { return cell_start_.size(); }
    // Largest glossy radiance channel over the bins of `node` (0 when not glossy).
    float MaxRadiance(NodeId node) const;
    // π × the glossy lobe's largest value (its peak "reflectance"), largest channel.
    double PeakReflectance(std::uint32_t surface) const { return surfaces_[surface].peak; }
    // The glossy lobe's angular width (Brdf::LobeWidth()), radians.
    double LobeWidth(std::uint32_t surface) const { return surfaces_[surface].lobe_width; }
    // Hemispherical average (1/2π)∫ L_g dω of the glossy radiance of `node`.
    Rgb AverageRadiance(const RadiositySystem& system, NodeId node) const;
    // The glossy radiosity ∫ L_g cosθ dω of `node`: the power per area its lobe reflects.
    Rgb ReflectedRadiosity(const RadiositySystem& system, NodeId node) const;
    std::size_t coefficient_count() const { return radiance_.size() + cluster_intensity_.size(); }
    // Module nodes (clusters) with a glossy radiant intensity table.
    std::size_t cluster_table_count() const { return cluster_node_.size(); }

  private:
    class Adjoint;
    static constexpr std::size_t kRecordSize = 5;  // K, d (3), source Morton code
    // A BRDF's glossy lobe on an n × n grid, in the local shading frame: one per material
    // (surfaces of one material share it).
    struct BrdfTable {
        // Sparse, CSR over incoming bins: outgoing bin and RGB value per entry.
        std::vector<std::uint32_t> row_offset, column;
        std::vector<float> value;
        std::vector<float> solid_angle, projected;  // per bin: ∫ dω and ∫ cosθ dω
        // Morton code of each row-major bin and the row-major bin of each Morton code.
        std::vector<std::uint16_t> morton, bin_of_morton;
    };
    struct SurfaceData {
        Brdf brdf;
        Frame frame;
        int resolution = 0;  // 0: diffuse
        double peak = 0;
        double lobe_width = 0;             // Brdf::LobeWidth(), radians
        const BrdfTable* table = nullptr;  // in tables_
    };

    // A glossy surface's bins projected onto the cluster sphere bins: for each entry, the
    // surface bin, the sphere bin and the weight ∫cosθ dω (over the part of the surface bin)
    // / ∫dω (of the sphere bin), so that Σ A · weight · L_g is the sphere bin's mean intensity.
    struct SphereProjection {
        std::vector<std::uint32_t> from, to;
        std::vector<float> weight;
    };

    explicit GlossyTransport(const RadiositySystem& system, const GlossySettings& settings);
    void SyncSlots(const RadiositySystem& system);
    // Glossy intensity tables of the module nodes above glossy surfaces (built once the
    // module nodes exist) and their refresh from the surface roots' radiance.
    void BuildClusterTables(const RadiositySystem& system);
    void UpdateClusterTables(const RadiositySystem& system);
    int SphereBin(const Vec3& direction) const;
    // Slot of `node` or of its nearest ancestor with one; kNoSlot for diffuse surfaces.
    std::uint32_t SlotOf(const RadiositySystem& system, NodeId node) const;
    // The cell of `slot` holding Morton code `code` (relative to its first): direct on the
    // full grid, else through the slot's block index and a search inside one block.
    std::uint32_t CellIndex(std::uint32_t slot, std::uint32_t code) const;
    void IndexBlocks(std::uint32_t slot);
    // The glossy radiance of `slot` in the cell holding Morton code `morton` (RGB).
    const float* RadianceAt(std::uint32_t slot, std::uint32_t morton) const;
    // The radiance of `slot` on its surface's full grid (row-major bins × 3).
    void Expand(std::uint32_t slot, const BrdfTable& table, std::vector<float>& fine) const;
    // The Haar projection of `fine` (row-major bins × 3) on Morton-ordered cells `starts`:
    // each cell's ∫cosθ dω-weighted mean, written to `out` (cells × 3).
    static void Restrict(const BrdfTable& table, const float* fine,
                         std::span<const std::uint16_t> starts, float* out);
    // The ∫cosθ dω-weighted mean of `fine` over Morton codes [begin, end), RGB.
    static void CellMean(const BrdfTable& table, const float* fine, std::size_t begin,
                         std::size_t end, double mean[3]);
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

    static constexpr std::uint32_t kNoSlot = 0xffffffffu;
    std::vector<std::unique_ptr<BrdfTable>> tables_;
    std::vector<SurfaceData> surfaces_;
    std::vector<std::uint32_t> slot_;        // per node
    std::vector<std::size_t> offset_;        // per slot: first float in gathered_/incoming_
    std::vector<NodeId> slot_node_;          // per slot
    std::vector<std::uint32_t> cell_first_;  // per slot: first cell in cell_start_
    std::vector<std::uint32_t> cell_count_;  // per slot
    std::vector<std::uint16_t> slot_bins_;   // per slot: bins of its surface's grid
    // Per slot, kBlocks entries: the cell holding the first code of each of the grid's 4 × 4
    // top-level blocks (fewer blocks on grids below 4 × 4).
    static constexpr std::uint32_t kBlocks = 16;
    std::vector<std::uint16_t> block_cell_;
    std::vector<std::uint16_t> cell_start_;  // per cell: first Morton code
    std::vector<float> radiance_;            // per cell × 3: the solution L_g
    std::vector<float> gathered_;            // per slot: bins × 3, glossy radiance gathered
    mutable std::vector<float> incoming_;    // per slot: bins × 3, irradiance by incoming bin
    std::vector<float> max_;                 // per slot: largest bin value at or below the node
    bool gathering_ = false;
    bool adaptive_ = true;
    int start_resolution_ = 4;

    // Ω-links: per module node above a glossy surface, its glossy intensity on 2 · M² sphere
    // bins (M = cluster_resolution) × 3, W/sr.
    int sphere_n_ = 16;
    std::vector<float> sphere_solid_angle_;          // per bin of one hemisphere square
    std::vector<std::uint32_t> surface_projection_;  // per surface: index into projections_
    std::vector<SphereProjection> projections_;
    std::vector<std::uint32_t> cluster_table_;        // per node id below the first element child
    std::vector<NodeId> cluster_node_;                // per table
    std::vector<float> cluster_intensity_;            // per table: 2 · M² × 3
    std::vector<float> cluster_max_;                  // per table: largest bin / node area
    std::vector<float> cluster_peak_, cluster_lobe_;  // per table: largest peak, narrowest lobe
    bool tables_built_ = false;
};

}  // namespace wavelux
