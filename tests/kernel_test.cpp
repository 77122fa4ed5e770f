// Tests of the quadrature rules, point kernels, Lambert's point-to-polygon form factor and the
// adaptive area-to-area form factor, against the closed-form references of ALGORITHMS.md §9.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "geometry/polygon.h"
#include "geometry/vec.h"
#include "kernel/form_factor.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "test_util.h"
#include "util/math.h"
#include "util/rng.h"

namespace wavelux {
namespace {

// A quad with vertices in the given cyclic order, reversed if needed so that its normal (from
// the vertex order) points along `facing`.
Polygon FacingQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& facing) {
    const Polygon p = Polygon::Quad(a, b, c, d);
    return Dot(p.Normal(), facing) >= 0 ? p : Polygon::Quad(d, c, b, a);
}

// Parallelogram origin + [0,1] e1 + [0,1] e2 facing `facing`.
Polygon Rect(const Vec3& o, const Vec3& e1, const Vec3& e2, const Vec3& facing) {
    return FacingQuad(o, o + e1, o + e1 + e2, o + e2, facing);
}

double RelErr(double value, double ref) {
    return std::abs(value / ref - 1);
}

// Howell C-14: perpendicular rectangles sharing an edge of length l, from the w-plate to the
// h-plate.
double HowellPerpendicular(double h, double w, double l) {
    const double H = h / l, W = w / l;
    const double H2 = H * H, W2 = W * W, S = H2 + W2;
    const double a = (1 + W2) * (1 + H2) / (1 + S);
    const double b = W2 * (1 + S) / ((1 + W2) * S);
    const double c = H2 * (1 + S) / ((1 + H2) * S);
    return (W * std::atan(1 / W) + H * std::atan(1 / H) -
            std::sqrt(S) * std::atan(1 / std::sqrt(S)) +
            0.25 * (std::log(a) + W2 * std::log(b) + H2 * std::log(c))) /
           (kPi * W);
}

// Differential area to a parallel a×b rectangle at height c with one corner right above it.
double CornerFormFactor(double a, double b, double c) {
    const double X = a / c, Y = b / c;
    return (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
            Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y))) /
           (2 * kPi);
}

// ∫ f over a polygon, exact for quadratics: split into triangles and use the edge-midpoint
// rule (A/3) Σ f(m_ij).
template <typename F>
double QuadraticReference(const Polygon& p, F f) {
    auto tri = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
        const double area = 0.5 * Length(Cross(b - a, c - a));
        return area / 3 * (f((a + b) * 0.5) + f((b + c) * 0.5) + f((c + a) * 0.5));
    };
    double s = tri(p.v[0], p.v[1], p.v[2]);
    if (p.IsQuad()) s += tri(p.v[0], p.v[2], p.v[3]);
    return s;
}

template <typename F>
double Integrate(const std::vector<QuadraturePoint>& rule, F f) {
    double s = 0;
    for (const QuadraturePoint& q : rule) s += q.w * f(q.p);
    return s;
}

// ---------------------------------------------------------------------------------------------
// Quadrature

// An n-point Gauss–Legendre rule integrates every monomial up to x^(2n-1) exactly and not x^2n;
// its weights sum to 1 and its nodes are symmetric about 1/2. Tolerance: 1e-15 (round-off).
TEST_CASE("Gauss-Legendre rules on [0,1] are exact to degree 2n-1", "[kernel]") {
    for (int n = 1; n <= kMaxGaussOrder; ++n) {
        const GaussRule& g = GaussLegendre(n);
        REQUIRE(g.n == n);
        double wsum = 0;
        for (int i = 0; i < n; ++i) {
            wsum += g.w[i];
            CHECK(g.w[i] > 0);
            CHECK(g.x[i] > 0);
            CHECK(g.x[i] < 1);
            if (i > 0) CHECK(g.x[i] > g.x[i - 1]);
            CHECK(g.x[i] + g.x[n - 1 - i] == Approx(1).margin(1e-15));
            CHECK(g.w[i] == Approx(g.w[n - 1 - i]).margin(1e-15));
        }
        CHECK(wsum == Approx(1).margin(1e-15));
        for (int k = 0; k <= 2 * n; ++k) {
            double s = 0;
            for (int i = 0; i < n; ++i) s += g.w[i] * std::pow(g.x[i], k);
            if (k <= 2 * n - 1) {
                CHECK(s == Approx(1.0 / (k + 1)).margin(1e-15));
            } else {
                CHECK(std::abs(s - 1.0 / (k + 1)) > 1e-12);  // degree 2n is not exact
            }
        }
    }
    // Closed forms and the values quoted in ALGORITHMS.md §3.
    const GaussRule& g2 = GaussLegendre(2);
    CHECK(g2.x[0] == Approx(0.5 - 0.5 / std::sqrt(3.0)).margin(1e-15));
    CHECK(g2.x[0] == Approx(0.2113249).margin(1e-7));
    const GaussRule& g3 = GaussLegendre(3);
    CHECK(g3.x[0] == Approx(0.5 - 0.5 * std::sqrt(0.6)).margin(1e-15));
    CHECK(g3.x[1] == 0.5);
    CHECK(g3.w[0] == Approx(5.0 / 18).margin(1e-15));
    CHECK(g3.w[1] == Approx(8.0 / 18).margin(1e-15));
    CHECK_THROWS_AS(GaussLegendre(0), std::invalid_argument);
    CHECK_THROWS_AS(GaussLegendre(kMaxGaussOrder + 1), std::invalid_argument);
}

// Polygon rules: weights sum to the area (orders 1..8); order n integrates polynomials of degree
// 2n-2 exactly on a skewed (non-parallelogram) planar quad and on a triangle, both in general
// position in 3D. References are the edge-midpoint rule on a triangulation (exact for quadratics)
// and, for higher degrees, the order-8 rule. Tolerance 1e-13 relative (round-off).
TEST_CASE("Polygon quadrature rules integrate low-degree polynomials exactly", "[kernel]") {
    // A planar convex quad in a tilted plane: o + s e1 + t e2 with a skewed corner layout.
    const Vec3 o{0.3, -0.2, 0.5}, e1{1.0, 0.2, 0.3}, e2{-0.1, 0.8, -0.4};
    auto at = [&](double s, double t) { return o + e1 * s + e2 * t; };
    const Polygon quad = Polygon::Quad(at(0, 0), at(1.3, 0.1), at(1.1, 1.2), at(-0.2, 0.9));
    const Polygon tri = Polygon::Triangle(at(0, 0), at(1.4, 0.3), at(0.2, 1.1));
    REQUIRE(quad.NonPlanarity() < 1e-14);

    auto linear = [](const Vec3& p) { return 1.5 + 2 * p.x - p.y + 3 * p.z; };
    auto quadratic = [](const Vec3& p) {
        return 1 - p.x + 2 * p.z + p.x * p.x + 0.5 * p.x * p.y - 2 * p.z * p.z + 0.7 * p.y * p.z;
    };
    auto quartic = [](const Vec3& p) {
        return p.x * p.x * p.x * p.y - 2 * p.y * p.y * p.z * p.z + p.z * p.z * p.z + p.x;
    };

    for (const Polygon& poly : {quad, tri}) {
        INFO(poly);
        for (int n = 1; n <= kMaxGaussOrder; ++n) {
            const auto rule = PolygonRule(poly, n);
            CHECK(int(rule.size()) == (poly.IsQuad() || n > 1 ? n * n : 1));
            CHECK(Integrate(rule, [](const Vec3&) { return 1.0; }) ==
                  Approx(poly.Area()).epsilon(1e-14));
            for (const QuadraturePoint& q : rule) CHECK(Length(q.p - poly.At(q.u, q.v)) < 1e-15);
        }
        // Degree 1: triangles from order 1 (centroid), quads from order 2.
        const int lin_order = poly.IsQuad() ? 2 : 1;
        CHECK(Integrate(PolygonRule(poly, lin_order), linear) ==
              Approx(QuadraticReference(poly, linear)).epsilon(1e-13));
        CHECK(Integrate(PolygonRule(poly, 2), quadratic) ==
              Approx(QuadraticReference(poly, quadratic)).epsilon(1e-13));
        // Degree 4 = 2n-2 at order 3.
        CHECK(Integrate(PolygonRule(poly, 3), quartic) ==
              Approx(Integrate(PolygonRule(poly, 8), quartic)).epsilon(1e-13));
    }
    // On a bilinear quad order 1 is only exact for constants (the Jacobian varies).
    CHECK(std::abs(Integrate(PolygonRule(quad, 1), linear) - QuadraticReference(quad, linear)) >
          1e-6);
    // On a parallelogram the Jacobian is constant: degree 2n-1 (cubic at order 2).
    const Polygon para = Polygon::Quad(at(0, 0), at(1, 0), at(1.3, 1), at(0.3, 1));
    auto cubic = [](const Vec3& p) { return p.x * p.x * p.y + p.z * p.z * p.z - p.x * p.y * p.z; };
    CHECK(Integrate(PolygonRule(para, 2), cubic) ==
          Approx(Integrate(PolygonRule(para, 8), cubic)).epsilon(1e-13));
}

// ---------------------------------------------------------------------------------------------
// Point kernels and Lambert's formula

// cosθx cosθy / (π r²): symmetric, zero when either side faces away. Two facing points at
// distance 2 on the common normal: 1 / (4π). Exact to round-off.
TEST_CASE("Point kernel 3D", "[kernel]") {
    const Vec3 x{0, 0, 0}, nx{0, 0, 1}, y{0, 0, 2}, ny{0, 0, -1};
    CHECK(PointKernel3D(x, nx, y, ny) == Approx(1 / (4 * kPi)).epsilon(1e-15));
    const Vec3 y2{1, 0.5, 2}, ny2 = Normalize(Vec3{-0.3, 0.1, -1});
    CHECK(PointKernel3D(x, nx, y2, ny2) == Approx(PointKernel3D(y2, ny2, x, nx)).epsilon(1e-15));
    CHECK(PointKernel3D(x, nx, y, -ny) == 0);
    CHECK(PointKernel3D(x, -nx, y, ny) == 0);
    CHECK(PointKernel3D(x, nx, x, nx) == 0);
}

// Unit square at height 1 with a corner above the point: 0.138532 (1e-6), and the closed form
// for other corner rectangles to 1e-12. The receiver-side (two-sided) form factor does not
// depend on the source's orientation; the one-sided one is 0 from behind.
TEST_CASE("Lambert point-to-polygon form factor: corner rectangle", "[kernel]") {
    const Vec3 y{0, 0, 0}, ny{0, 0, 1};
    const Polygon down = Rect({0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1});
    const Polygon up = Rect({0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    CHECK(PointToPolygonFormFactor(y, ny, down) == Approx(0.138532).margin(1e-6));
    CHECK(PointToPolygonFormFactor(y, ny, down) ==
          Approx(CornerFormFactor(1, 1, 1)).epsilon(1e-12));
    CHECK(PointToPolygonFormFactor(y, ny, up) == Approx(CornerFormFactor(1, 1, 1)).epsilon(1e-12));
    CHECK(PointToPolygonFormFactorOneSided(y, ny, down) ==
          Approx(CornerFormFactor(1, 1, 1)).epsilon(1e-12));
    CHECK(PointToPolygonFormFactorOneSided(y, ny, up) == 0);

    const Polygon r2 = Rect({0, 0, 1.3}, {2, 0, 0}, {0, 0.5, 0}, {0, 0, -1});
    CHECK(PointToPolygonFormFactor(y, ny, r2) ==
          Approx(CornerFormFactor(2, 0.5, 1.3)).epsilon(1e-12));
    // A triangle is half of that rectangle (split along its diagonal) by additivity.
    const Polygon t1 = Polygon::Triangle(r2.v[0], r2.v[1], r2.v[2]);
    const Polygon t2 = Polygon::Triangle(r2.v[0], r2.v[2], r2.v[3]);
    CHECK(PointToPolygonFormFactor(y, ny, t1) + PointToPolygonFormFactor(y, ny, t2) ==
          Approx(PointToPolygonFormFactor(y, ny, r2)).epsilon(1e-13));
    // Seen edge-on (y in the source plane): 0.
    const Polygon edge_on = Rect({1, 0, -0.5}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0});
    CHECK(PointToPolygonFormFactor({1, 0.5, 0}, ny, edge_on) == 0);
}

// A regular 64-gon (as a triangle fan) of area A on the axis at distance d approximates the
// disc value A / (π d² + A) within 1e-3 (the polygon/disc shape difference is ~1e-4).
TEST_CASE("Lambert point-to-polygon form factor: on-axis disc", "[kernel]") {
    const int n = 64;
    for (auto [area, d] : {std::pair{kPi, 1.0}, std::pair{1.0, 2.0}, std::pair{3.0, 0.4}}) {
        const double rc = std::sqrt(2 * area / (n * std::sin(2 * kPi / n)));  // circumradius
        const Vec3 c{0.2, -0.1, d};
        double f = 0;
        for (int i = 0; i < n; ++i) {
            const double a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
            const Polygon t =
                Polygon::Triangle(c, c + Vec3{rc * std::cos(a0), rc * std::sin(a0), 0},
                                  c + Vec3{rc * std::cos(a1), rc * std::sin(a1), 0});
            f += PointToPolygonFormFactor({0.2, -0.1, 0}, {0, 0, 1}, t);
        }
        CHECK(f == Approx(area / (kPi * d * d + area)).margin(1e-3));
    }
}

// A polygon crossing the receiver's tangent plane only counts above the horizon: a big square
// standing perpendicular through the tangent plane equals its upper half (to round-off), and in
// general position the clipped Lambert value matches brute-force quadrature of the point kernel
// (which is 0 below the horizon; composite 256×256 Gauss-4 rule; its kink at the horizon limits it
// to ~1e-8).
TEST_CASE("Lambert point-to-polygon form factor: horizon clipping", "[kernel]") {
    const Vec3 y{0, 0, 0}, ny{0, 0, 1};
    const Polygon full = Rect({1, -1, -1}, {0, 2, 0}, {0, 0, 2}, {-1, 0, 0});
    const Polygon upper = Rect({1, -1, 0}, {0, 2, 0}, {0, 0, 1}, {-1, 0, 0});
    const double f_upper = PointToPolygonFormFactor(y, ny, upper);
    CHECK(f_upper > 0.05);
    CHECK(PointToPolygonFormFactor(y, ny, full) == Approx(f_upper).epsilon(1e-14));
    CHECK(PointToPolygonFormFactorOneSided(y, ny, full) == Approx(f_upper).epsilon(1e-14));
    const Polygon lower = Rect({1, -1, -1}, {0, 2, 0}, {0, 0, 1}, {-1, 0, 0});
    CHECK(PointToPolygonFormFactor(y, ny, lower) == 0);

    // General position: tilted receiver normal, skewed quad partly below the horizon.
    const Vec3 y2{0.1, 0.2, -0.1}, ny2 = Normalize(Vec3{0.3, -0.2, 1});
    const Vec3 o{-0.8, 0.6, -0.9}, e1{1.9, -0.2, 0.3}, e2{0.2, 0.6, 1.8};
    const Polygon q = FacingQuad(o, o + e1 * 1.1, o + e1 + e2 * 1.2, o + e2 * 0.9, {0, -1, 0});
    REQUIRE(q.NonPlanarity() < 1e-14);
    const Vec3 nq = q.Normal();
    double brute = 0;
    const int m = 256;
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) {
            const Polygon cell = Polygon::Quad(
                q.At(double(i) / m, double(j) / m), q.At(double(i + 1) / m, double(j) / m),
                q.At(double(i + 1) / m, double(j + 1) / m), q.At(double(i) / m, double(j + 1) / m));
            brute += Integrate(PolygonRule(cell, 4),
                               [&](const Vec3& x) { return PointKernel3D(x, nq, y2, ny2); });
        }
    }
    const double lambert = PointToPolygonFormFactorOneSided(y2, ny2, q);
    CHECK(lambert > 0.02);
    CHECK(lambert == Approx(brute).epsilon(1e-7));
}

// ---------------------------------------------------------------------------------------------
// Area-to-area form factors (no visibility)

// Howell C-11, directly opposed unit squares: within 1e-4 of the quoted 6-digit values and
// 1e-6 relative of the closed form.
TEST_CASE("Area form factor: parallel rectangles (Howell C-11)", "[kernel]") {
    const Polygon r = Rect({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    for (auto [c, ref] :
         {std::pair{1.0, 0.199825}, std::pair{2.0, 0.068590}, std::pair{0.5, 0.415253}}) {
        const Polygon s = Rect({0, 0, c}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1});
        const double f = AreaFormFactor(r, s);
        CHECK(RelErr(f, ref) < 1e-4);
        CHECK(RelErr(f, test::HowellParallel(1, 1, c)) < 1e-6);
    }
    // A non-square case of the closed form.
    const Polygon r2 = Rect({0, 0, 0}, {2, 0, 0}, {0, 0.5, 0}, {0, 0, 1});
    const Polygon s2 = Rect({0, 0, 0.7}, {2, 0, 0}, {0, 0.5, 0}, {0, 0, -1});
    CHECK(RelErr(AreaFormFactor(r2, s2), test::HowellParallel(2, 0.5, 0.7)) < 1e-6);
}

// Howell C-14, perpendicular rectangles with a common edge (touching: the point form factor has
// a log-singular derivative at the shared edge). 1e-3 relative of the quoted values; 1e-5 of the
// closed form.
TEST_CASE("Area form factor: perpendicular rectangles with a common edge (Howell C-14)",
          "[kernel]") {
    struct Case {
        double h, w, ref;
    };
    for (const Case& k : {Case{1, 1, 0.200044}, Case{2, 1, 0.232853}, Case{1, 2, 0.116426}}) {
        // w-plate in z = 0 (receiver), h-plate in y = 0 (source); common edge along x, l = 1.
        const Polygon w_plate = Rect({0, 0, 0}, {1, 0, 0}, {0, k.w, 0}, {0, 0, 1});
        const Polygon h_plate = Rect({0, 0, 0}, {1, 0, 0}, {0, 0, k.h}, {0, 1, 0});
        const double f = AreaFormFactor(w_plate, h_plate);
        CHECK(RelErr(f, k.ref) < 1e-3);
        CHECK(RelErr(f, HowellPerpendicular(k.h, k.w, 1)) < 1e-5);
    }
}

// Two unit squares hinged on a shared edge at dihedral angle α (touching): 1e-3 relative of the
// §9 table's 6-digit values.
TEST_CASE("Area form factor: hinged unit squares", "[kernel]") {
    const Polygon r = Rect({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    for (auto [deg, ref] :
         {std::pair{30.0, 0.619028}, std::pair{45.0, 0.483348}, std::pair{60.0, 0.370905},
          std::pair{90.0, 0.200044}, std::pair{120.0, 0.086615}, std::pair{135.0, 0.048309},
          std::pair{150.0, 0.021345}}) {
        const double a = deg * kPi / 180;
        const Polygon s = Rect({0, 0, 0}, {1, 0, 0}, {0, std::cos(a), std::sin(a)},
                               {0, std::sin(a), -std::cos(a)});
        INFO("angle " << deg);
        CHECK(RelErr(AreaFormFactor(r, s), ref) < 1e-3);
    }
}

// Closed unit cube, all faces facing inward: the form factors from one face to the other five
// sum to 1 (enclosure rule) within 1e-3; faces never see themselves or
// coplanar/back-facing polygons.
TEST_CASE("Area form factor: closed cube enclosure sums to one", "[kernel]") {
    const Vec3 ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1};
    const Polygon faces[6] = {
        Rect({0, 0, 0}, ex, ey, ez),  Rect({0, 0, 1}, ex, ey, -ez), Rect({0, 0, 0}, ex, ez, ey),
        Rect({0, 1, 0}, ex, ez, -ey), Rect({0, 0, 0}, ey, ez, ex),  Rect({1, 0, 0}, ey, ez, -ex),
    };
    double sum = 0;
    for (int j = 1; j < 6; ++j) sum += AreaFormFactor(faces[0], faces[j]);
    CHECK(sum == Approx(1).margin(1e-3));
    CHECK(sum == Approx(1).margin(1e-6));
    CHECK(AreaFormFactor(faces[0], faces[0]) == 0);
    const Polygon neighbour = Rect({1, 0, 0}, ex, ey, ez);  // coplanar
    CHECK(AreaFormFactor(faces[0], neighbour) == 0);
    const Polygon away = Rect({0, 0, 1}, ex, ey, ez);  // above, but facing away
    CHECK(AreaFormFactor(faces[0], away) == 0);
}

// Reciprocity A_i F_ij = A_j F_ji for unequal, non-parallel rectangles: the two sides are
// computed by different integrations (receiver quadrature × exact source), so agreement tests
// both. 1e-5 relative. The second pair has each polygon partly behind the
// other's plane, which exercises clipping on both sides.
TEST_CASE("Area form factor: reciprocity", "[kernel]") {
    const Polygon a = Rect({0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1});
    const Polygon b = Rect({0.5, -0.3, 0.8}, {0.6, 0.2, 0.1}, Vec3{-0.2, 1.1, 0.9} * 0.8,
                           Normalize(Vec3{0.1, -0.6, -1}));
    for (const Polygon& s :
         {b, Rect({-0.4, 0.3, -0.5}, {0.5, 0.1, 1.4}, {0.2, 1.2, 0.1}, Vec3{1, 0.1, -0.3})}) {
        const double fab = AreaFormFactor(a, s), fba = AreaFormFactor(s, a);
        INFO(s);
        CHECK(fab > 0.01);
        CHECK(RelErr(a.Area() * fab, s.Area() * fba) < 1e-5);
    }
}

// Triangles: a quad source split into two triangles gives F(quad) = F(tri1) + F(tri2), and
// the same additivity (area-weighted) with triangle receivers. 1e-6 relative.
TEST_CASE("Area form factor: triangles are additive", "[kernel]") {
    const Polygon r = Rect({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    const Vec3 o{0.2, -0.1, 0.6}, e1{1.1, 0.2, 0.3}, e2{-0.3, 0.9, 0.4};
    const Polygon q = FacingQuad(o, o + e1, o + e1 * 0.8 + e2 * 1.3, o + e2, {0, 0, -1});
    REQUIRE(q.NonPlanarity() < 1e-14);
    const Polygon t1 = Polygon::Triangle(q.v[0], q.v[1], q.v[2]);
    const Polygon t2 = Polygon::Triangle(q.v[0], q.v[2], q.v[3]);
    const double fq = AreaFormFactor(r, q);
    CHECK(fq > 0.05);
    CHECK(RelErr(AreaFormFactor(r, t1) + AreaFormFactor(r, t2), fq) < 1e-6);
    const double aq = q.Area() * AreaFormFactor(q, r);
    const double at = t1.Area() * AreaFormFactor(t1, r) + t2.Area() * AreaFormFactor(t2, r);
    CHECK(RelErr(at, aq) < 1e-6);
    CHECK(RelErr(aq, r.Area() * fq) < 1e-6);  // reciprocity across the two methods
    // A touching triangle pair (shared edge, 90°): the triangle's share of Howell's unit squares.
    const Polygon h_plate = Rect({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0});
    const Polygon h1 = Polygon::Triangle(h_plate.v[0], h_plate.v[1], h_plate.v[2]);
    const Polygon h2 = Polygon::Triangle(h_plate.v[0], h_plate.v[2], h_plate.v[3]);
    CHECK(RelErr(AreaFormFactor(r, h1) + AreaFormFactor(r, h2), 0.200044) < 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Flatland

// Composite Gauss–Legendre nodes on [0,1]: `uniform` equal intervals, or a mesh graded
// geometrically toward 0 (ratio 1/4, 24 levels) for integrands singular at 0.
std::vector<std::pair<double, double>> Nodes1D(bool graded) {
    const GaussRule& g = GaussLegendre(8);
    std::vector<std::pair<double, double>> out;
    auto interval = [&](double a, double b) {
        for (int i = 0; i < g.n; ++i) out.push_back({a + (b - a) * g.x[i], (b - a) * g.w[i]});
    };
    if (!graded) {
        for (int k = 0; k < 8; ++k) interval(k / 8.0, (k + 1) / 8.0);
        return out;
    }
    double b = 1;
    for (int k = 0; k < 24; ++k, b *= 0.25) interval(b * 0.25, b);
    interval(0, b);
    return out;
}

// Flatland form factors by double quadrature of cosθx cosθy / (2r) against Hottel's crossed
// strings: parallel unit segments at distance 1 → √2 − 1 (1e-4), perpendicular unit segments
// sharing an endpoint → 1 − √2/2 (touching; graded mesh; 1e-3).
TEST_CASE("Flatland kernel reproduces Hottel's crossed strings", "[kernel]") {
    const auto uni = Nodes1D(false);
    double par = 0;
    for (auto [s, ws] : uni)
        for (auto [t, wt] : uni) par += ws * wt * PointKernel2D({s, 0}, {0, 1}, {t, 1}, {0, -1});
    CHECK(par == Approx(std::sqrt(2.0) - 1).margin(1e-4));
    CHECK(par == Approx(std::sqrt(2.0) - 1).epsilon(1e-12));

    const auto graded = Nodes1D(true);
    double perp = 0;
    for (auto [s, ws] : graded)
        for (auto [t, wt] : graded) perp += ws * wt * PointKernel2D({s, 0}, {0, 1}, {0, t}, {1, 0});
    CHECK(perp == Approx(1 - std::sqrt(2.0) / 2).margin(1e-3));
    CHECK(perp == Approx(1 - std::sqrt(2.0) / 2).epsilon(1e-9));
    // Back-facing: zero.
    CHECK(PointKernel2D({0, 0}, {0, -1}, {0, 1}, {0, -1}) == 0);
}

// ---------------------------------------------------------------------------------------------
// Visibility

// Two parallel unit squares at distance 1 with an opaque square of side 0.5 centred halfway
// between them. Independent reference: from a receiver point y the occluder's shadow on the
// source plane is the square 2o − y (o on the occluder), side 1, so the blocked point form
// factor is Lambert's formula on (shadow ∩ source); integrating that over the receiver (smooth
// on the four quarters, Gauss-8 composite) gives F_blocked to ~1e-10, and
// F_occluded = F_unoccluded − F_blocked. The nested adaptive quadrature at rel_tol 1e-3 must
// match within 1e-4 absolute (~1e-3 relative). A Monte Carlo estimate of
// F_blocked (200k point pairs, fixed seed) must agree with both within 4 standard errors.
struct OccluderScene {
    Polygon receiver = Rect({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    Polygon source = Rect({0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1});
    // Analytic segment–square intersection with the occluder [0.25,0.75]² × {0.5}.
    VisibilityFn vis = [](const Vec3& a, const Vec3& b) {
        const double dz = b.z - a.z;
        if (dz == 0) return true;
        const double t = (0.5 - a.z) / dz;
        if (t <= 0 || t >= 1) return true;
        const Vec3 p = a + (b - a) * t;
        return !(p.x >= 0.25 && p.x <= 0.75 && p.y >= 0.25 && p.y <= 0.75);
    };
    // Blocked point form factor at receiver point (x, y, 0).
    double BlockedAt(double x, double y) const {
        const double x0 = std::max(0.0, 0.5 - x), x1 = std::min(1.0, 1.5 - x);
        const double y0 = std::max(0.0, 0.5 - y), y1 = std::min(1.0, 1.5 - y);
        const Polygon shadow = Rect({x0, y0, 1}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, {0, 0, -1});
        return PointToPolygonFormFactorOneSided({x, y, 0}, {0, 0, 1}, shadow);
    }
};

TEST_CASE("Area form factor with an occluder", "[kernel]") {
    const OccluderScene sc;
    // Semi-analytic blocked form factor: 4 quarters × 4×4 cells × Gauss-8².
    const GaussRule& g = GaussLegendre(8);
    const int cells = 8;  // per unit length; multiple of 2 so cells align with the kinks at 1/2
    double blocked = 0;
    for (int a = 0; a < cells; ++a)
        for (int b = 0; b < cells; ++b)
            for (int i = 0; i < g.n; ++i)
                for (int j = 0; j < g.n; ++j)
                    blocked += g.w[i] * g.w[j] / (cells * cells) *
                               sc.BlockedAt((a + g.x[i]) / cells, (b + g.x[j]) / cells);
    const double unoccluded = test::HowellParallel(1, 1, 1);
    const double expected = unoccluded - blocked;
    CHECK(blocked == Approx(0.10031860).margin(1e-7));  // regression value of this reference

    const FormFactorResult occ = AreaFormFactorDetailed(sc.receiver, sc.source, &sc.vis, 1e-3);
    CHECK(occ.converged);
    CHECK(occ.value == Approx(expected).margin(1e-4));
    CHECK(std::abs(occ.value - expected) <= occ.error);  // the error estimate is conservative

    // Monte Carlo: F_blocked = A_s E[K(x, y) (1 − V(x, y))], x, y uniform on the squares.
    Rng rng(20240611);
    const int n = 200000;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < n; ++k) {
        const Vec3 y = sc.receiver.Sample(rng.Uniform(), rng.Uniform());
        const Vec3 x = sc.source.Sample(rng.Uniform(), rng.Uniform());
        const double v = sc.vis(y, x) ? 0.0 : PointKernel3D(x, {0, 0, -1}, y, {0, 0, 1});
        sum += v;
        sum2 += v * v;
    }
    const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / (n - 1));
    INFO("MC blocked " << mean << " ± " << se << ", semi-analytic " << blocked << ", nested "
                       << unoccluded - occ.value);
    CHECK(std::abs(mean - blocked) < 4 * se);
    CHECK(std::abs(mean - (unoccluded - occ.value)) < 4 * se);

    // Point version at a receiver point whose shadow edge (y = 0.2382) lies in the margin
    // between Gauss nodes of neighbouring pieces: must still match (rel_tol 1e-4 of unoccluded).
    const Vec3 y{0.61803, 0.261803, 0};
    const double exact =
        PointToPolygonFormFactorOneSided(y, {0, 0, 1}, sc.source) - sc.BlockedAt(y.x, y.y);
    const FormFactorResult pt =
        PointToPolygonFormFactorVisible(y, {0, 0, 1}, sc.source, sc.vis, 1e-4);
    CHECK(pt.value == Approx(exact).margin(1e-4 * 0.221));
}

// With nothing in the way the nested visibility quadrature must reproduce the unoccluded form
// factor, including touching surfaces (Howell's perpendicular squares) and polygons that cross
// each other's planes (clipping on both sides). 1e-3 relative at rel_tol 1e-3.
TEST_CASE("Area form factor with clear visibility equals the unoccluded one", "[kernel]") {
    const VisibilityFn clear = [](const Vec3&, const Vec3&) { return true; };
    const OccluderScene sc;
    CHECK(RelErr(AreaFormFactor(sc.receiver, sc.source, &clear, 1e-3), test::HowellParallel(1, 1, 1)) <
          1e-3);
    const Polygon r = Rect({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    const Polygon h = Rect({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0});
    CHECK(RelErr(AreaFormFactor(r, h, &clear, 1e-3), HowellPerpendicular(1, 1, 1)) < 1e-3);
    const Polygon a = Rect({0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1});
    const Polygon s = Rect({-0.4, 0.3, -0.5}, {0.5, 0.1, 1.4}, {0.2, 1.2, 0.1}, {1, 0.1, -0.3});
    CHECK(RelErr(AreaFormFactor(s, a, &clear, 1e-3), AreaFormFactor(s, a)) < 1e-3);
}

}  // namespace
}  // namespace wavelux
