#pragma once
// TwoScaleFilters: the 1D multiresolution structure of a tree-wavelet family on [0,1]
// (ALGORITHMS.md §3). M scaling functions φ_0..φ_{M-1} per interval and M wavelets ψ_0..ψ_{M-1},
// both written in the scaling functions of the two half intervals:
//
//   φ_i(x) = Σ_j H[0](i,j) √2 φ_j(2x) + H[1](i,j) √2 φ_j(2x−1)
//   ψ_i(x) = Σ_j G[0](i,j) √2 φ_j(2x) + G[1](i,j) √2 φ_j(2x−1)
//
// Families:
//   haar  M = 1, φ_0 = 1.
//   m2/m3 Alpert's multiwavelets: φ = orthonormal Legendre polynomials of degree < M.
//   f2    flatlets with two boxes: V⁰ = piecewise constants on the two halves, spanned by
//         φ_0 = 1 and φ_1 = +1 on [0,½), −1 on [½,1) (orthonormal; φ_0 is the average).
// For every family the wavelet space W is the subspace of V¹ whose moments 0..M−1 vanish
// (for the Legendre families that is exactly the orthogonal complement of V⁰). Within W the
// wavelets are orthonormal and ordered by extra vanishing moments: ψ_k is orthogonal to
// x^M .. x^(2M−2−k), so ψ_0 has 2M−1 vanishing moments and ψ_(M−1) has M. For f2 this gives
// ψ_0 ∝ (1,−3,3,−1) and ψ_1 ∝ (1,−1,−1,1) on the four quarters (seed Figure 6: both have
// two vanishing moments); ψ_1 is orthogonal to V⁰, ψ_0 is not (flatlets are not an
// orthogonal wavelet basis), so analysis uses the inverse of the synthesis matrix.
//
// All functions are unit-norm in L²[0,1]; for every family [H0 H1; G0 G1] is invertible, and
// orthogonal for haar, m2, m3.

#include <array>
#include <string_view>
#include <vector>

namespace wavelux {

// Small dense row-major matrix.
struct SmallMatrix {
    int rows = 0, cols = 0;
    std::vector<double> a;
    SmallMatrix() = default;
    SmallMatrix(int r, int c) : rows(r), cols(c), a(std::size_t(r) * std::size_t(c), 0.0) {}
    double& operator()(int i, int j) { return a[std::size_t(i) * std::size_t(cols) + j]; }
    double operator()(int i, int j) const { return a[std::size_t(i) * std::size_t(cols) + j]; }
};

struct TwoScaleFilters {
    std::string_view family;
    int m = 1;
    bool orthogonal = true;        // wavelets orthogonal to the scaling functions
    bool flatlet = false;          // f2: piecewise-constant scaling functions
    std::array<SmallMatrix, 2> H;  // scaling filters, M×M
    std::array<SmallMatrix, 2> G;  // wavelet filters, M×M

    // φ_i(x) and ψ_i(x) on [0,1] (x outside [0,1] gives 0).
    double Scaling(int i, double x) const;
    double Wavelet(int i, double x) const;

    // One analysis step: from the 2M fine coefficients (child 0's M, then child 1's M, each in
    // the orthonormal basis √2 φ_j(2x−c)) to M coarse scaling and M wavelet coefficients, such
    // that Synthesize(Analyze(f)) = f.
    void Analyze(const double* fine, double* coarse, double* detail) const;
    void Synthesize(const double* coarse, const double* detail, double* fine) const;

    // (2M)×(2M): [coarse; detail] = analysis · fine, the inverse transpose of [H0 H1; G0 G1].
    SmallMatrix analysis;
};

// The filters of a family ("haar", "f2", "m2", "m3"), built once; throws SettingsError for
// other names.
const TwoScaleFilters& FiltersFor(std::string_view family);

// Orthonormal Legendre polynomial of degree k (0..3) on [0,1]: √(2k+1) P_k(2x−1).
double Legendre01(int k, double x);

}  // namespace wavelux
