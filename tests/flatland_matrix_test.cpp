// Tests of the flatland coupling matrices (lib/flatland/operator_matrix.h): closed-form form
// factors, the wavelet realizations as changes of basis, and the sparsity claims of the seed
// chapter §3.2–§3.4.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "basis/two_scale.h"
#include "flatland/operator_matrix.h"
#include "util/error.h"

using namespace wavelux;
using namespace wavelux::flatland;

namespace {

const char* kFamilies[] = {"haar", "f2", "m2", "m3"};
const Configuration kConfigs[] = {Configuration::kParallel, Configuration::kPerpendicular};

// Hottel's crossed strings, F = (crossed − uncrossed) / (2 L1) (ALGORITHMS.md §9): parallel
// unit segments at distance 1: (2√2 − 2)/2 = √2 − 1; unit segments meeting at a right angle:
// (1 + 1 − 0 − √2)/2 = 1 − √2/2.
double Hottel(Configuration c) {
    return c == Configuration::kParallel ? std::sqrt(2.0) - 1 : 1 - std::sqrt(0.5);
}

double MaxAbs(const std::vector<double>& a) {
    double m = 0;
    for (double v : a) m = std::max(m, std::abs(v));
    return m;
}

double Frobenius(const std::vector<double>& a) {
    double s = 0;
    for (double v : a) s += v * v;
    return std::sqrt(s);
}

std::vector<double> Nodal(Configuration c, const char* family, int n) {
    return RealizedMatrix(c, family, n, Realization::kNodal);
}

std::uint64_t Kept(Configuration c, const char* family, int n, Realization r, double eps) {
    const std::vector<double> a = RealizedMatrix(c, family, n, r);
    const std::vector<double> x = ProjectNodal(family, n, TestRadiosity);
    const double e[] = {eps};
    return Threshold(r, family, n, a.data(), e, x).thresholds[0].kept;
}

}  // namespace

TEST_CASE("flatland: summed nodal entries reproduce Hottel's crossed-strings form factor",
          "[flatland]") {
    // The constant function 1 on a unit segment is Σ_e √h φ_(e,0) (orthonormal φ_0 = 1/√h), so
    // ⟨1 | K 1⟩ = h Σ_(e,e') G_(e,0),(e',0) = L1 F12 = F12: the form factor between the whole
    // segments, whatever the element count or polynomial order. For the box families every
    // nodal function is a box (f2: half-element boxes of length h/2).
    for (Configuration c : kConfigs)
        for (const char* family : kFamilies) {
            const int n = 16;
            INFO(Name(c) << " " << family);
            const int m = FiltersFor(family).m, size = n * m;
            const std::vector<double> a = Nodal(c, family, n);
            const bool boxes = std::string(family) == "haar" || std::string(family) == "f2";
            const int stride = boxes ? 1 : m;  // the φ_0 of every element, or every box
            const double h = boxes ? 1.0 / size : 1.0 / n;
            double sum = 0;
            for (int i = 0; i < size; i += stride)
                for (int j = 0; j < size; j += stride) sum += a[std::size_t(i) * size + j];
            CHECK(h * sum == Approx(Hottel(c)).margin(1e-10));
        }
}

TEST_CASE("flatland: Legendre quadrature agrees with crossed strings next to the corner",
          "[flatland]") {
    // With M = 1 the Legendre block is the box entry by quadrature (Duffy on the corner pair,
    // graded subdivision next to it); the exact value is the sub-segments' crossed strings.
    for (Configuration c : kConfigs) {
        const Geometry g = GeometryOf(c);
        const int n = 8;
        const double h = 1.0 / n;
        for (int i : {0, 1, 2, 7})
            for (int j : {0, 1, 3, 7}) {
                INFO(Name(c) << " i=" << i << " j=" << j);
                double block = 0;
                LegendreBlock(g, 1, n, i, j, &block);
                const double exact =
                    CrossedStrings(g.receiver.At(i * h), g.receiver.At((i + 1) * h),
                                   g.source.At(j * h), g.source.At((j + 1) * h)) /
                    h;
                CHECK(block == Approx(exact).epsilon(1e-10));
            }
    }
}

TEST_CASE("flatland: the coarsest realized entry is the segment form factor", "[flatland]") {
    // In both wavelet realizations the first row and column belong to the coarsest scaling
    // function φ_0 = 1 on [0,1] (primal for f2), so entry (0,0) = ⟨1 | K 1⟩ = F12.
    for (Configuration c : kConfigs)
        for (const char* family : kFamilies)
            for (Realization r : {Realization::kStandard, Realization::kNonStandard}) {
                INFO(Name(c) << " " << family << " " << Name(r));
                const std::vector<double> a = RealizedMatrix(c, family, 8, r);
                CHECK(a[0] == Approx(Hottel(c)).margin(1e-10));
            }
}

TEST_CASE("flatland: orthogonal wavelet realizations preserve the Frobenius norm", "[flatland]") {
    // Haar, M2 and M3 wavelets with their scaling functions form orthonormal bases, so both
    // realizations are orthogonal changes of basis W G Wᵀ and ‖·‖_F is invariant. (F2 is
    // projected with its primal functions, S G Sᵀ with S not orthogonal: not invariant.)
    for (Configuration c : kConfigs)
        for (const char* family : {"haar", "m2", "m3"}) {
            const std::vector<double> nodal = Nodal(c, family, 16);
            for (Realization r : {Realization::kStandard, Realization::kNonStandard}) {
                INFO(Name(c) << " " << family << " " << Name(r));
                CHECK(Frobenius(RealizedMatrix(c, family, 16, r)) ==
                      Approx(Frobenius(nodal)).epsilon(1e-12));
            }
        }
}

TEST_CASE("flatland: inverse transforms recover the nodal matrix", "[flatland]") {
    for (Configuration c : kConfigs)
        for (const char* family : kFamilies) {
            const std::vector<double> nodal = Nodal(c, family, 16);
            for (Realization r : {Realization::kStandard, Realization::kNonStandard}) {
                INFO(Name(c) << " " << family << " " << Name(r));
                std::vector<double> a = RealizedMatrix(c, family, 16, r);
                InverseTransform(r, family, 16, a.data());
                double err = 0;
                for (std::size_t k = 0; k < a.size(); ++k)
                    err = std::max(err, std::abs(a[k] - nodal[k]));
                CHECK(err <= 1e-13 * MaxAbs(nodal));
            }
        }
}

TEST_CASE("flatland: products taken in a realization equal the nodal product", "[flatland]") {
    // y = G x computed as (back-transform) · G_realized · (transformed x): for f2 this checks the
    // primal-projection bookkeeping (x by Analyze, y back with S⁻¹), for the non-standard form
    // the level-by-level application with the over-represented vector.
    for (Configuration c : kConfigs)
        for (const char* family : kFamilies) {
            const int n = 16;
            const std::vector<double> nodal = Nodal(c, family, n);
            const std::vector<double> x = ProjectNodal(family, n, TestRadiosity);
            const std::size_t size = x.size();
            std::vector<double> y(size, 0.0);
            for (std::size_t i = 0; i < size; ++i)
                for (std::size_t j = 0; j < size; ++j) y[i] += nodal[i * size + j] * x[j];
            for (Realization r : kRealizations) {
                INFO(Name(c) << " " << family << " " << Name(r));
                const std::vector<double> a = RealizedMatrix(c, family, n, r);
                const std::vector<double> yr = ApplyRealized(r, family, n, a.data(), x);
                double err = 0;
                for (std::size_t i = 0; i < size; ++i) err = std::max(err, std::abs(yr[i] - y[i]));
                CHECK(err <= 1e-12 * MaxAbs(y));
            }
        }
}

TEST_CASE("flatland: f2 entries are primal-primal couplings <psi_i | K psi_j>", "[flatland]") {
    // The standard realization's entries between the coarsest functions (block 0: φ0, φ1) and
    // the level-0 wavelets (interleaved block n/2: ψ0, ψ1) must equal vᵀ G w with v, w the
    // nodal (box) coefficients of the primal functions, taken from TwoScaleFilters::Scaling and
    // ::Wavelet (exact: all are piecewise constant on the 2n boxes).
    const TwoScaleFilters& f = FiltersFor("f2");
    const int n = 4, size = 2 * n;
    const double hb = 1.0 / size;
    const Configuration c = Configuration::kPerpendicular;
    const std::vector<double> nodal = Nodal(c, "f2", n);
    const std::vector<double> a = RealizedMatrix(c, "f2", n, Realization::kStandard);
    auto coefficients = [&](bool wavelet, int k) {
        std::vector<double> v(size);
        for (int b = 0; b < size; ++b) {
            const double x = (b + 0.5) * hb;
            v[std::size_t(b)] = std::sqrt(hb) * (wavelet ? f.Wavelet(k, x) : f.Scaling(k, x));
        }
        return v;
    };
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) {
            const std::vector<double> v = coefficients(false, p), w = coefficients(true, q);
            double expected = 0;
            for (int i = 0; i < size; ++i)
                for (int j = 0; j < size; ++j)
                    expected +=
                        v[std::size_t(i)] * nodal[std::size_t(i) * size + j] * w[std::size_t(j)];
            INFO("phi" << p << " psi" << q);
            CHECK(a[std::size_t(p) * size + (n / 2) * 2 + q] == Approx(expected).margin(1e-13));
        }
}

TEST_CASE("flatland: more vanishing moments keep fewer entries at equal eps", "[flatland]") {
    // Seed §3.2, eq. (4): a coefficient against a wavelet with M vanishing moments is bounded by
    // |I|^M sup|∂^M K|, so for the smooth kernel of the parallel segments (no singularity on the
    // closed domain) the entries fall off faster with more vanishing moments: Haar (1) keeps
    // more than F2 and M2 (2), which keep more than M3 (3). Same nodal space size N = 256 for
    // haar (n = 256), f2 and m2 (n = 128); m3 at n = 128 has even more functions (384).
    // (At the perpendicular corner the kernel is singular and the entries touching the corner do
    // not decay with the level, so there the ordering holds only once eps is small enough.)
    const Configuration c = Configuration::kParallel;
    for (Realization r : {Realization::kStandard, Realization::kNonStandard})
        for (double eps : {1e-3, 1e-4}) {
            INFO(Name(r) << " eps=" << eps);
            const std::uint64_t haar = Kept(c, "haar", 256, r, eps);
            const std::uint64_t f2 = Kept(c, "f2", 128, r, eps);
            const std::uint64_t m2 = Kept(c, "m2", 128, r, eps);
            const std::uint64_t m3 = Kept(c, "m3", 128, r, eps);
            INFO("haar " << haar << " f2 " << f2 << " m2 " << m2 << " m3 " << m3);
            CHECK(haar > f2);
            CHECK(haar > m2);
            CHECK(f2 > m3);
            CHECK(m2 > m3);
        }
}

TEST_CASE("flatland: the non-standard realization keeps fewer entries", "[flatland]") {
    // Non-standard couples only functions of the same level (P_i G Q_i, Q_i G P_i, Q_i G Q_i),
    // the standard form every pair of levels (seed §3.4), so it needs fewer significant
    // entries where the kernel is singular: at the perpendicular corner the Q_l G Q_l' entries
    // of the standard form stay large for every pair of levels near the corner.
    {
        const Configuration c = Configuration::kPerpendicular;
        for (double eps : {1e-2, 1e-3, 1e-4}) {
            INFO("perpendicular m3 eps=" << eps);
            CHECK(Kept(c, "m3", 64, Realization::kNonStandard, eps) <
                  Kept(c, "m3", 64, Realization::kStandard, eps));
        }
    }
    // Parallel Haar, n = 256, eps = 1e-3: non-standard keeps fewer entries, by a small margin
    // because this kernel is smooth: with Haar's single vanishing moment the P_i G Q_i blocks
    // decay only like 2^(−2i), and at eps = 1e-4 the order reverses. Kept as a regression
    // check of the table in docs/flatland.md.
    const Configuration c = Configuration::kParallel;
    const std::uint64_t nonstandard = Kept(c, "haar", 256, Realization::kNonStandard, 1e-3);
    const std::uint64_t standard = Kept(c, "haar", 256, Realization::kStandard, 1e-3);
    INFO("non-standard " << nonstandard << " standard " << standard);
    CHECK(nonstandard < standard);
}

TEST_CASE("flatland: thresholding error shrinks with eps, display layout is a permutation",
          "[flatland]") {
    const Configuration c = Configuration::kPerpendicular;
    const int n = 32;
    const std::vector<double> x = ProjectNodal("m2", n, TestRadiosity);
    const double eps[] = {1e-2, 1e-3, 1e-4};
    for (Realization r : kRealizations) {
        INFO(Name(r));
        const std::vector<double> a = RealizedMatrix(c, "m2", n, r);
        const RealizationSparsity s = Threshold(r, "m2", n, a.data(), eps, x);
        CHECK(s.max_abs == Approx(MaxAbs(a)));
        for (std::size_t k = 0; k + 1 < s.thresholds.size(); ++k) {
            CHECK(s.thresholds[k].kept <= s.thresholds[k + 1].kept);
            CHECK(s.thresholds[k].matvec_error >= s.thresholds[k + 1].matvec_error);
        }
        std::vector<double> sorted = a, shown = PyramidLayout(a, "m2", n, r);
        std::sort(sorted.begin(), sorted.end());
        std::sort(shown.begin(), shown.end());
        CHECK(sorted == shown);
    }
}

TEST_CASE("flatland: bad settings are rejected", "[flatland]") {
    CHECK_THROWS_AS(ParseConfiguration("diagonal"), SettingsError);
    CHECK_THROWS_AS(ParseRealization("mixed"), SettingsError);
    CHECK_THROWS_AS(CheckElementCount(12), SettingsError);
    CHECK_THROWS_AS(CheckElementCount(1), SettingsError);
    CHECK_THROWS_AS(RealizedMatrix(Configuration::kParallel, "d4", 8, Realization::kNodal),
                    SettingsError);
    const double bad[] = {0.0};
    CHECK_THROWS_AS(MeasureSparsity(Configuration::kParallel, "haar", 8, bad), SettingsError);
}
