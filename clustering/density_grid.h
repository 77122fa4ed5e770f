#pragma once
// DensityGrid: Sillion's volume view of a scene as a sparse grid of extinction coefficients,
// κ = (surface area inside the voxel) / (4 · voxel volume), stored in an OpenVDB FloatGrid.
// Transmittance along a segment is exp(−∫ κ dl), the visibility estimate of cluster links
// (ALGORITHMS.md §4) that replaces shadow rays for large clusters. The grid can be written
// as a .vdb file (grid name "density") for viewing in Blender or Houdini.
//
// OpenVDB stays inside density_grid.cpp; this header does not include it.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "geometry/vec.h"

namespace wavelux {

struct Scene;
class Interrupter;

class DensityGrid {
  public:
    // Deposits every surface's area into the voxels of size `voxel_size` it covers, with
    // stratified points (about four per voxel the surface spans, at least one).
    static DensityGrid Build(const Scene& scene, double voxel_size,
                             Interrupter* interrupter = nullptr);
    DensityGrid(DensityGrid&&) noexcept;
    DensityGrid& operator=(DensityGrid&&) noexcept;
    ~DensityGrid();

    double voxel_size() const;
    std::size_t active_voxels() const;
    // κ at a point (0 outside the active voxels).
    double Extinction(const Vec3& p) const;
    // ∫ κ dl along the segment a→b (midpoint rule at quarter-voxel steps).
    double OpticalDepth(const Vec3& a, const Vec3& b) const;
    // exp(−OpticalDepth(a, b)).
    double Transmittance(const Vec3& a, const Vec3& b) const {
        return std::exp(-OpticalDepth(a, b));
    }
    // Writes the grid atomically as OpenVDB; throws IoError.
    void WriteVdb(const std::string& path) const;

  private:
    struct Impl;
    explicit DensityGrid(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace wavelux
