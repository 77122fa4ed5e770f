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
// from bin j's centre direction. An outgoing entry is the lobe's mean over 2 × 2 stratified
// directions of its bin for a lobe the grid resolves; for a sharp one (bsdf/lobe_resolution.h)
// it is the ∫cosθ dω-weighted mean of the lobe over the bin, (1/P_bin) ∫_bin f cosθ dω, from
// 64 × 64 stratified draws of the lobe's own sampling, so a row reflects the lobe's albedo
// whatever its width (a mirror's row is one bin of value ρ/P_bin). Rows are sparse: each drops its
// smallest entries, up to 0.1% of the row's reflected power (f · ∫cosθ dω) and none above 1% of the
// row's largest value.
struct BrdfTable {
    // CSR over incoming bins: outgoing bin and RGB value (3 floats) per entry.
    std::vector<std::uint32_t> row_offset, column;
    std::vector<float> value;
    std::vector<float> solid_angle, projected;  // per bin: ∫ dω and ∫ cosθ dω
    // Morton code of each row-major bin and the row-major bin of each Morton code.
    std::vector<std::uint16_t> morton, bin_of_morton;
    // Prefix sums of `projected` in Morton order (bins + 1): a code range's ∫cosθ dω.
    std::vector<double> projected_below;

    std::size_t bins() const { return morton.size(); }
    // ∫cosθ dω over Morton codes [begin, end).
    double ProjectedOver(std::size_t begin, std::size_t end) const {
        return projected_below[end] - projected_below[begin];
    }
    std::size_t MemoryBytes() const;
};

// The table of `brdf`'s glossy lobe on an n × n grid, by bin means of the lobe's power when
// `sharp`, by stratified point values otherwise.
BrdfTable BuildBrdfTable(const Brdf& brdf, int n, bool sharp = false);
// The table's largest value, largest channel.
double TablePeak(const BrdfTable& table);

// A surface's glossy lobe as the radiance module keeps it: its BRDF, shading frame, grid
// resolution (0: diffuse) and shared table.
struct GlossySurface {
    Brdf brdf;
    Frame frame;
    int resolution = 0;
    bool sharp = false;  // the lobe is narrower than the finest grid resolves
    // π × the lobe's largest value, largest channel; for a sharp lobe that of the widest lobe
    // its grid does not resolve, with the same reflectance.
    double peak = 0;
    double oracle_scale = 1;  // sharp: peak / (π × the table's peak)
    // Brdf::LobeWidth(), radians; a sharp lobe's is the width its grid resolves.
    double lobe_width = 0;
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

// IncomingRows() in three floats, for a link record: the first row with the steps to the
// others packed as an integer, and the bilinear fractions along i and j. false (and a negative
// first float) at or below the horizon.
bool PackIncomingRows(const Vec3& local, int n, float packed[3]);
// Unpacks PackIncomingRows(); false when there are no rows.
bool UnpackIncomingRows(const float packed[3], int n, int rows[4], float weights[4]);
// Adds `irradiance` to incoming rows `in` (bins × 3) as packed by PackIncomingRows().
void AddPackedIncoming(const float packed[3], int n, const Rgb& irradiance, float* in);

// Adds `irradiance` arriving from local direction `local` to incoming rows `in` (bins × 3),
// spread bilinearly by IncomingRows().
void BinIncoming(const Vec3& local, int n, const Rgb& irradiance, float* in);

}  // namespace wavelux
