// Tests of the wavelet bases: 1D two-scale filters against ALGORITHMS.md §3, and the 2D
// element bases (push/pull, reproduction, power conservation, coupling blocks).

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "basis/tree_basis.h"
#include "basis/two_scale.h"
#include "hierarchy/hierarchy.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "util/rng.h"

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
    const double h0[3][3] = {
        {1 / r2, 0, 0}, {-r3 / (2 * r2), 1 / (2 * r2), 0}, {0, -r15 / (4 * r2), 1 / (4 * r2)}};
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

TEST_CASE("Haar push and pull: identity and power conservation", "[basis]") {
    const TreeBasis haar("haar");
    const float parent[1] = {3.5f};
    float kids[4][1];
    for (int c = 0; c < 4; ++c) haar.Push(4, c, parent, kids[c]);
    const std::span<const float> spans[4] = {kids[0], kids[1], kids[2], kids[3]};
    const float areas[4] = {1.0f, 2.0f, 0.5f, 0.5f};
    float back[1];
    haar.Pull(4, spans, areas, 4.0f, back);
    CHECK(back[0] == Approx(parent[0]));  // pull(push(c)) = c
    // Power (area × radiosity) is conserved by the pull.
    const float values[4][1] = {{1.0f}, {2.0f}, {3.0f}, {4.0f}};
    const std::span<const float> vs[4] = {values[0], values[1], values[2], values[3]};
    haar.Pull(4, vs, areas, 4.0f, back);
    CHECK(back[0] * 4.0f == Approx(1 * 1.0 + 2 * 2.0 + 0.5 * 3.0 + 0.5 * 4.0));
}

TEST_CASE("Haar coupling equals the area form factor", "[basis]") {
    const TreeBasis haar("haar");
    // Howell C-11: parallel unit squares at distance 1.
    const Polygon r = Polygon::Quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    const Polygon s = Polygon::Quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1});
    const int order = haar.CouplingOrder(r, s);
    std::vector<QuadraturePoint> pts;
    AppendPolygonRule(r, order, pts);
    std::vector<float> vis(pts.size(), 1.0f), half(pts.size(), 0.5f);
    float k[1];
    haar.Coupling(r, r.Normal(), s, s.Normal(), pts, vis, k);
    CHECK(k[0] == Approx(0.199825).epsilon(1e-3));
    haar.Coupling(r, r.Normal(), s, s.Normal(), pts, half, k);
    CHECK(k[0] == Approx(0.5 * 0.199825).epsilon(1e-3));
}

namespace {
// A non-square parallelogram and a general triangle (affine parameterizations).
const Polygon kParallelogram = Polygon::Quad({0, 0, 0}, {2, 0, 0}, {2.5, 1, 0}, {0.5, 1, 0});
const Polygon kTriangle = Polygon::Triangle({0, 0, 0}, {1.5, 0.2, 0}, {0.3, 1.1, 0});

bool InDomain(int count, double u, double v) {
    return count == 4 || u + v <= 1;
}
}  // namespace

TEST_CASE("tree bases: push reproduces the parent exactly, pull inverts push, power is kept",
          "[basis]") {
    Rng rng(7);
    for (const char* name : kFamilies) {
        const TreeBasis basis(name);
        const int n = basis.size();
        for (const Polygon* shape : {&kParallelogram, &kTriangle}) {
            const int count = shape->count;
            INFO(name << (count == 3 ? " triangle" : " quad"));
            std::vector<float> parent(std::size_t(n), 0.0f);
            for (int k = 0; k < basis.FunctionCount(count); ++k)
                parent[std::size_t(k)] = float(rng.Uniform() * 2 - 1);
            std::vector<float> kids[4];
            for (int c = 0; c < 4; ++c) {
                kids[c].resize(std::size_t(n));
                basis.Push(count, c, parent, kids[c]);
                // The child's expansion equals the parent's at random points of the child.
                for (int t = 0; t < 20; ++t) {
                    double u = rng.Uniform(), v = rng.Uniform();
                    if (!InDomain(count, u, v)) u = 1 - u, v = 1 - v;
                    double pu = u, pv = v;
                    Hierarchy::FromChildParameter(count, c, pu, pv);
                    CHECK(basis.Evaluate(count, kids[c], u, v) ==
                          Approx(basis.Evaluate(count, parent, pu, pv)).margin(1e-5));
                }
            }
            // Affine shapes: every child has a quarter of the area, and pull∘push = identity.
            const std::array<Polygon, 4> sub = shape->Subdivide();
            float areas[4];
            for (int c = 0; c < 4; ++c) areas[c] = float(sub[std::size_t(c)].Area());
            const std::span<const float> spans[4] = {kids[0], kids[1], kids[2], kids[3]};
            std::vector<float> back(static_cast<std::size_t>(n));
            basis.Pull(count, spans, areas, float(shape->Area()), back);
            for (int k = 0; k < n; ++k)
                CHECK(back[std::size_t(k)] == Approx(parent[std::size_t(k)]).margin(1e-5));
            // Arbitrary children and unequal areas (a non-parallelogram quad): the pull keeps
            // the total power Σ A·B₀ (B₀ is the element average).
            std::vector<float> any[4];
            const float skew[4] = {0.7f, 1.3f, 1.1f, 0.9f};
            double child_power = 0, total_area = 0;
            for (int c = 0; c < 4; ++c) {
                any[c].resize(std::size_t(n), 0.0f);
                for (int k = 0; k < basis.FunctionCount(count); ++k)
                    any[c][std::size_t(k)] = float(rng.Uniform());
                child_power += double(skew[c]) * any[c][0];
                total_area += skew[c];
            }
            const std::span<const float> anys[4] = {any[0], any[1], any[2], any[3]};
            basis.Pull(count, anys, skew, float(total_area), back);
            CHECK(back[0] * total_area == Approx(child_power).epsilon(1e-6));
        }
    }
}

TEST_CASE("tree bases: the coupling block reproduces the point form factor to order M", "[basis]") {
    // A unit square receiver under a parallel, offset unit square source at height 1: the
    // irradiance (form factor from a receiver point) is smooth, so the receiver's projected
    // expansion Σ_i K(i,0) φ_i(x) approaches Lambert's point form factor as M grows.
    const Polygon r = Polygon::Quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    const Polygon s = Polygon::Quad({0.5, 0, 1}, {0.5, 1, 1}, {1.5, 1, 1}, {1.5, 0, 1});
    double previous = 1e9;
    for (const char* name : {"haar", "m2", "m3"}) {
        const TreeBasis basis(name);
        const int n = basis.size();
        std::vector<QuadraturePoint> pts;
        AppendPolygonRule(r, basis.CouplingOrder(r, s), pts);
        std::vector<float> vis(pts.size(), 1.0f), k(std::size_t(n * n));
        basis.Coupling(r, r.Normal(), s, s.Normal(), pts, vis, k);
        std::vector<float> column(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) column[std::size_t(i)] = k[std::size_t(i * n)];
        double err2 = 0;
        const int grid = 16;
        for (int a = 0; a < grid; ++a)
            for (int b = 0; b < grid; ++b) {
                const double u = (a + 0.5) / grid, v = (b + 0.5) / grid;
                const double exact = PointToPolygonFormFactorOneSided(r.At(u, v), r.Normal(), s);
                const double d = basis.Evaluate(4, column, u, v) - exact;
                err2 += d * d / (grid * grid);
            }
        const double rms = std::sqrt(err2);
        INFO(name << " rms " << rms);
        CHECK(rms < 0.5 * previous);
        previous = rms;
        // Coefficient 0 is the area form factor in every basis (Howell C-11 offset by half:
        // checked against the Haar block, which the tests above tie to the closed form).
        if (std::string(name) != "haar") {
            const TreeBasis haar("haar");
            std::vector<QuadraturePoint> hp;
            AppendPolygonRule(r, haar.CouplingOrder(r, s), hp);
            std::vector<float> hv(hp.size(), 1.0f);
            float k0[1];
            haar.Coupling(r, r.Normal(), s, s.Normal(), hp, hv, k0);
            CHECK(k[0] == Approx(k0[0]).epsilon(2e-4));
        }
    }
}
