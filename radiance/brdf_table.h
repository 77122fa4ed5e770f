#pragma once
// A BRDF's glossy lobe tabulated on an n × n grid over Christensen's hemisphere square
// (bsdf/hemisphere_map.h), in the local shading frame, and the helpers of that grid. Bins are
// numbered row-major, b = j·n + i for the bin covering u ∈ [i/n, (i+1)/n), v ∈ [j/n, (j+1)/n);
// their Morton codes order them so that every quadtree cell of the square is a contiguous range.
// n is a power of two, at most 64.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bsdf/brdf.h"
#include "bsdf/hemisphere_map.h"
#include "geometry/vec.h"
#include "util/rgb.h"

namespace wavelux {

// f_g(incoming bin centre, outgoing bin) of one lobe: row j holds the lobe for light arriving
// from bin j's centre direction; each outgoing entry is the lobe's mean over 2 × 2 stratified
// directions of its bin. Rows are sparse: each drops its smallest entries, up to 0.1% of the row's
// reflected power (f · ∫cosθ dω) and none above 1% of the row's largest value.
struct BrdfTable {
    // CSR over incoming bins: outgoing bin and RGB value (3 floats) per entry.
    std::vector<std::uint32_t> row_offset, column;
    std::vector<float> value;
    std::vector<float> solid_angle, projected;  // per bin: ∫ dω and ∫ cosθ dω
    // Morton code of each row-major bin and the row-major bin of each Morton code.
    std::vector<std::uint16_t> morton, bin_of_morton;

    std::size_t bins() const { return morton.size(); }
    std::size_t MemoryBytes() const;
};

// The table of `brdf`'s glossy lobe on an n × n grid.
BrdfTable BuildBrdfTable(const Brdf& brdf, int n);

// A surface's glossy lobe as the radiance module keeps it: its BRDF, shading frame, grid
// resolution (0: diffuse) and shared table.
struct GlossySurface {
    Brdf brdf;
    Frame frame;
    int resolution = 0;
    double peak = 0;                   // π × the lobe's largest value, largest channel
    double lobe_width = 0;             // Brdf::LobeWidth(), radians
    const BrdfTable* table = nullptr;  // owned by the module, shared by surfaces of a material
};

// --- the n × n grid ------------------------------------------------------------------------

inline int GridBins(int n) {
    return n * n;
}

// Centre direction (local frame) of bin `b` of an n × n grid, or of sub-cell (sx, sy) of its
// `sub` × `sub` stratification.
Vec3 BinDirection(int b, int n, int sx = 0, int sy = 0, int sub = 1);

// Solid angle and projected solid angle of each bin of an n × n grid (the map's Jacobian on an
// 8 × 8 midpoint rule per bin).
void BinMeasures(int n, std::vector<float>& solid_angle, std::vector<float>& projected);

// Morton code of bin (i, j): the bits of i and j interleaved, i first.
std::uint16_t Morton(int i, int j);

// The bin holding local direction `local`, or −1 at or below the horizon.
int LocalBin(const Vec3& local, int n);

// The four incoming bins (table rows) whose centres surround local direction `local`, and
// their bilinear weights; false at or below the horizon.
bool IncomingRows(const Vec3& local, int n, int rows[4], float weights[4]);

// Adds `irradiance` arriving from local direction `local` to incoming rows `in` (bins × 3),
// spread bilinearly by IncomingRows().
void BinIncoming(const Vec3& local, int n, const Rgb& irradiance, float* in);

}  // namespace wavelux
