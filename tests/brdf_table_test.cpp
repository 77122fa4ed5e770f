// BrdfTable (radiance/brdf_table.h): the tabulated lobes of glossy radiance.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "bsdf/brdf.h"
#include "bsdf/lobe_resolution.h"
#include "radiance/brdf_table.h"

using namespace wavelux;

TEST_CASE("brdf table: a sharp lobe's rows hold its albedo", "[glossy]") {
    // A sharp lobe's row j is (1/P_bin) ∫_bin f(ω_j, ω) cosθ dω per outgoing bin, so
    // Σ_bins f_bin P_bin is the directional albedo a(ω_j) = ∫ f cosθ dω, whatever the lobe's
    // width. Checked against the BRDF's own Monte Carlo albedo (10⁵ samples, standard error
    // under 10⁻³ here) for a Ward lobe of α = 0.01 on the 32 × 32 grid, far narrower than a
    // bin: the table is a 32 × 32-point stratified quadrature of the lobe's sampling and drops
    // up to 0.1% of a row's power to sparsity, so agreement within 0.002 + 4σ. Point values
    // (the resolved lobes' rule) would miss the lobe between the bin's sample directions.
    const Brdf brdf = Brdf::Ward(Rgb(0.3f), Rgb(0.5f), 0.01, 0.01);
    const int n = 32;
    REQUIRE(IsSharpLobe(brdf.LobeWidth(), n));
    const BrdfTable table = BuildBrdfTable(brdf, n, true);
    const BrdfTable points = BuildBrdfTable(brdf, n, false);
    auto row_albedo = [](const BrdfTable& t, int row) {
        double a = 0;
        for (std::uint32_t e = t.row_offset[std::size_t(row)];
             e < t.row_offset[std::size_t(row) + 1]; ++e)
            a += double(t.value[3 * e]) * t.projected[t.column[e]];
        return a;
    };
    double worst_points = 0;
    for (int row = 0; row < n * n; row += 37) {
        const Vec3 wi = BinDirection(row, n);
        const AlbedoEstimate mc =
            brdf.EstimateDirectionalAlbedo(wi, 100000, 3 + std::uint64_t(row));
        const double lobe = mc.mean[0] - 0.3;  // the diffuse part is exact in the estimate
        INFO("row " << row << ", cosθ " << wi.z << ": table " << row_albedo(table, row)
                    << ", Monte Carlo " << lobe);
        CHECK(std::abs(row_albedo(table, row) - lobe) <= 0.002 + 4 * mc.standard_error[0]);
        worst_points = std::max(worst_points, std::abs(row_albedo(points, row) - lobe));
    }
    CHECK(worst_points > 0.05);  // the test can tell the two rules apart
}

TEST_CASE("brdf table: packed incoming rows unpack to IncomingRows", "[glossy]") {
    // Link records keep a receiver's incoming rows packed in three floats; unpacked they must
    // be the rows and bilinear weights IncomingRows() gives (weights to float rounding).
    for (const int n : {8, 32, 64}) {
        for (int k = 0; k < 200; ++k) {
            const double u = (k % 20 + 0.37) / 20, v = (k / 20 + 0.61) / 10;
            const Vec3 local = UnitSquareToHemisphere({u, v});
            int rows[4], unpacked[4];
            float w[4], uw[4];
            REQUIRE(IncomingRows(local, n, rows, w));
            float packed[3];
            REQUIRE(PackIncomingRows(local, n, packed));
            REQUIRE(UnpackIncomingRows(packed, n, unpacked, uw));
            for (int q = 0; q < 4; ++q) {
                CHECK(unpacked[q] == rows[q]);
                CHECK(uw[q] == Approx(w[q]).margin(1e-6));
            }
        }
        float packed[3];
        CHECK_FALSE(PackIncomingRows({0, 0, -1}, n, packed));
        int rows[4];
        float w[4];
        CHECK_FALSE(UnpackIncomingRows(packed, n, rows, w));
    }
}
