// Tests of the wavelet bases: 1D two-scale filters against ALGORITHMS.md §3, and the 2D
// element bases (push/pull, reproduction, power conservation, coupling blocks).

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "basis/two_scale.h"
#include "kernel/quadrature.h"

using namespace wavelux;

namespace {
const char* kFamilies[] = {"haar", "f2", "m2", "m3"};

double Moment(const TwoScaleFilters& f, int wavelet, int k) {
    // ψ is polynomial on each quarter: composite Gauss is exact.
    const GaussRule& g = GaussLegendre(6);
    double sum = 0;
    for (int q = 0; q < 4; ++q)
        for (int i = 0; i < g.n; ++i) {
            const double x = 0.25 * (q + g.x[i]);
            sum += 0.25 * g.w[i] * std::pow(x, k) * f.Wavelet(wavelet, x);
        }
    return sum;
}
}  // namespace

TEST_CASE("two-scale filters match the closed forms of ALGORITHMS.md §3", "[basis]") {
    const double r2 = std::sqrt(2.0), r3 = std::sqrt(3.0), r15 = std::sqrt(15.0);
    const TwoScaleFilters& haar = FiltersFor("haar");
    CHECK(haar.H[0](0, 0) == Approx(1 / r2).margin(1e-12));
    CHECK(haar.H[1](0, 0) == Approx(1 / r2).margin(1e-12));
    const TwoScaleFilters& m3 = FiltersFor("m3");
    // Rows: φ0, φ1, φ2; H0 has the minus signs.
    const double h0[3][3] = {{1 / r2, 0, 0},
                             {-r3 / (2 * r2), 1 / (2 * r2), 0},
                             {0, -r15 / (4 * r2), 1 / (4 * r2)}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            CHECK(m3.H[0](i, j) == Approx(h0[i][j]).margin(1e-12));
            // H1 differs from H0 in the sign of odd (i + j): reflection x → 1 − x.
            CHECK(m3.H[1](i, j) == Approx(((i + j) % 2 ? -1 : 1) * h0[i][j]).margin(1e-12));
        }
    const TwoScaleFilters& m2 = FiltersFor("m2");
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) CHECK(m2.H[0](i, j) == Approx(h0[i][j]).margin(1e-12));
}

TEST_CASE("two-scale filters: orthonormality, vanishing moments, perfect reconstruction",
          "[basis]") {
    for (const char* name : kFamilies) {
        INFO(name);
        const TwoScaleFilters& f = FiltersFor(name);
        const int m = f.m;
        // H0 H0ᵀ + H1 H1ᵀ = I: the scaling functions are orthonormal on [0,1].
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j) {
                double hh = 0, gg = 0, hg = 0;
                for (int c = 0; c < 2; ++c)
                    for (int k = 0; k < m; ++k) {
                        hh += f.H[c](i, k) * f.H[c](j, k);
                        gg += f.G[c](i, k) * f.G[c](j, k);
                        hg += f.H[c](i, k) * f.G[c](j, k);
                    }
                CHECK(hh == Approx(i == j ? 1.0 : 0.0).margin(1e-12));
                CHECK(gg == Approx(i == j ? 1.0 : 0.0).margin(1e-12));
                // Multiwavelets are orthogonal to the scaling space; flatlets are not.
                if (f.orthogonal) CHECK(hg == Approx(0.0).margin(1e-12));
            }
        // ψ_k has 2M−1−k vanishing moments, and the next one does not vanish.
        for (int k = 0; k < m; ++k) {
            const int vanishing = 2 * m - 1 - k;
            for (int e = 0; e < vanishing; ++e) CHECK(Moment(f, k, e) == Approx(0.0).margin(1e-12));
            CHECK(std::abs(Moment(f, k, vanishing)) > 1e-4);
        }
        // Analysis inverts synthesis.
        double fine[6], coarse[3], detail[3], back[6];
        for (int i = 0; i < 2 * m; ++i) fine[i] = std::sin(1.0 + 3.0 * i);
        f.Analyze(fine, coarse, detail);
        f.Synthesize(coarse, detail, back);
        for (int i = 0; i < 2 * m; ++i) CHECK(back[i] == Approx(fine[i]).margin(1e-12));
    }
    CHECK_FALSE(FiltersFor("f2").orthogonal);
}

TEST_CASE("flatlet F2 wavelets are the quarter-box functions of the seed's Figure 6", "[basis]") {
    const TwoScaleFilters& f = FiltersFor("f2");
    const double quarter[4] = {0.125, 0.375, 0.625, 0.875};
    const double psi0[4] = {1, -3, 3, -1}, psi1[4] = {1, -1, -1, 1};
    for (int q = 0; q < 4; ++q) {
        CHECK(f.Wavelet(0, quarter[q]) == Approx(psi0[q] / std::sqrt(5.0)).margin(1e-12));
        CHECK(f.Wavelet(1, quarter[q]) == Approx(psi1[q]).margin(1e-12));
    }
}
