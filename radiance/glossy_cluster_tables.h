#pragma once
// GlossyClusterTables: the glossy radiant intensity of the clusters (module nodes) above glossy
// surfaces, what an Ω-link reads. A cluster's table is I_g(ω) = Σ_j A_j cosθ_j L_g,j(ω) (W/sr,
// RGB) over its surfaces j, piecewise constant on two hemisphere squares over the world sphere
// (z ≥ 0 and z < 0, M × M bins each). Each glossy surface's bins are projected onto the sphere
// bins once (2 × 2 directions per bin, conserving ∫cosθ dω), and the tables are summed up the
// cluster tree from the surface roots' radiance.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "radiance/brdf_table.h"
#include "radiance/directional_cells.h"
#include "util/rgb.h"

namespace wavelux {

class GlossyClusterTables {
  public:
    // `resolution` = M, a power of two ≤ 64.
    explicit GlossyClusterTables(int resolution) : m_(resolution) {}

    bool built() const { return built_; }
    // Finds the module nodes above glossy `surfaces` (per input surface, resolution 0 when
    // diffuse) and projects the surfaces' bins. Once, after the module nodes exist.
    void Build(const Hierarchy& h, std::span<const GlossySurface> surfaces);
    // Recomputes every table from the radiance `cells` hold for the surface roots.
    void Update(const Hierarchy& h, std::span<const GlossySurface> surfaces,
                const DirectionalCells& cells);
    void Reset();

    // The glossy intensity of module node `node` toward unit world direction `direction`
    // (zero without a table).
    Rgb Intensity(NodeId node, const Vec3& direction) const;
    // The largest intensity bin of `node`'s table divided by its area (0 without a table).
    float MaxRadiance(NodeId node) const;
    // The largest peak reflectance below `node` as far as its narrowest lobe is narrower than
    // `angular_size`, as DirectionalReflectance() (0 without a table).
    double Reflectance(NodeId node, double angular_size) const;

    std::size_t table_count() const { return node_.size(); }
    std::size_t coefficient_count() const { return intensity_.size(); }
    std::size_t MemoryBytes() const;

  private:
    static constexpr std::uint32_t kNone = 0xffffffffu;
    // A glossy surface's bins on the sphere bins: for each entry, the surface bin, the sphere
    // bin and the weight ∫cosθ dω (over the part of the surface bin) / ∫dω (of the sphere bin),
    // so that Σ A · weight · L_g is the sphere bin's mean intensity.
    struct Projection {
        std::vector<std::uint32_t> from, to;
        std::vector<float> weight;
    };

    int SphereBin(const Vec3& direction) const;
    std::size_t TableSize() const { return std::size_t(2 * m_ * m_) * 3; }
    std::uint32_t Table(NodeId node) const { return node < table_.size() ? table_[node] : kNone; }

    int m_ = 16;
    bool built_ = false;
    std::vector<float> solid_angle_;                 // per bin of one hemisphere square
    std::vector<std::uint32_t> surface_projection_;  // per surface: index into projections_
    std::vector<Projection> projections_;
    std::vector<std::uint32_t> table_;  // per node id below the first element child
    std::vector<NodeId> node_;          // per table
    std::vector<float> intensity_;      // per table: 2 · M² × 3
    std::vector<float> max_;            // per table: largest bin / node area
    std::vector<float> peak_, lobe_;    // per table: largest peak, narrowest lobe
};

}  // namespace wavelux
