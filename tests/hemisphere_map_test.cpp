// Christensen's hemisphere↔square map and the shading frames (lib/bsdf/hemisphere_map.h):
// solid angle and projected solid angle through the Jacobian, the Jacobian against the mapped
// cells' areas, round trips, coverage of exactly the upper hemisphere, orthonormal frames.
// Quadratures use the midpoint rule on the square (error O(h²)).

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "bsdf/brdf.h"
#include "bsdf/hemisphere_map.h"
#include "test_util.h"
#include "util/math.h"
#include "util/rng.h"

using namespace wavelux;

// ---- hemisphere map -------------------------------------------------------------------------

TEST_CASE("hemisphere map: ∫dω = 2π and ∫cosθ dω = π through the Jacobian", "[bsdf]") {
    // Solid angle of the hemisphere and its projected solid angle (the Lambertian π).
    const int n = 2000;
    double solid = 0, projected = 0;
    test::ForEachQuadraturePoint(n, [&](const Vec3& w, double dw) {
        solid += dw;
        projected += w.z * dw;
    });
    CHECK(solid == Approx(2 * kPi).epsilon(1e-4));
    CHECK(projected == Approx(kPi).epsilon(1e-4));

    // The [0, 1]² parameterisation with its own Jacobian (4× the [−1, 1]² one).
    double solid01 = 0, projected01 = 0;
    const double h = 1.0 / n;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const Vec2 uv{(i + 0.5) * h, (j + 0.5) * h};
            const double dw = UnitSquareToHemisphereJacobian(uv) * h * h;
            solid01 += dw;
            projected01 += UnitSquareToHemisphere(uv).z * dw;
        }
    }
    CHECK(solid01 == Approx(2 * kPi).epsilon(1e-4));
    CHECK(projected01 == Approx(kPi).epsilon(1e-4));
}

TEST_CASE("hemisphere map: the Jacobian is the area of the mapped cell", "[bsdf]") {
    // |∂ω/∂x × ∂ω/∂y| by central differences (step 1e-6: truncation ~1e-12, rounding ~1e-10),
    // away from the diagonals |x| = |y| where ρ = max(|x|, |y|) has a kink.
    Rng rng(11);
    const double d = 1e-6;
    int checked = 0;
    while (checked < 2000) {
        const Vec2 p{2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1};
        if (std::abs(std::abs(p.x) - std::abs(p.y)) < 1e-3 || std::hypot(p.x, p.y) < 1e-3) continue;
        if (std::max(std::abs(p.x), std::abs(p.y)) > 1 - 1e-3) continue;
        const Vec3 dx =
            (SquareToHemisphere({p.x + d, p.y}) - SquareToHemisphere({p.x - d, p.y})) / (2 * d);
        const Vec3 dy =
            (SquareToHemisphere({p.x, p.y + d}) - SquareToHemisphere({p.x, p.y - d})) / (2 * d);
        INFO("p = (" << p.x << ", " << p.y << ")");
        CHECK(SquareToHemisphereJacobian(p) == Approx(Length(Cross(dx, dy))).epsilon(1e-6));
        ++checked;
    }
    // Near the origin J → (π²/4) max(|cosφ|, |sinφ|)²: a finite, direction-dependent limit.
    CHECK(SquareToHemisphereJacobian({0, 0}) == Approx(kPi * kPi / 4).epsilon(1e-12));
    CHECK(SquareToHemisphereJacobian({1e-9, 0}) == Approx(kPi * kPi / 4).epsilon(1e-12));
    CHECK(SquareToHemisphereJacobian({0, -1e-300}) == Approx(kPi * kPi / 4).epsilon(1e-12));
    CHECK(SquareToHemisphereJacobian({1e-9, 1e-9}) == Approx(kPi * kPi / 8).epsilon(1e-12));
    // Bounded by π²/4 everywhere; π/2 at the axis points of the boundary (θ = π/2, ρ/r = 1).
    CHECK(SquareToHemisphereJacobian({1, 0}) == Approx(kPi / 2).epsilon(1e-12));
    for (int i = 0; i < 1000; ++i) {
        const Vec2 p{2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1};
        CHECK(SquareToHemisphereJacobian(p) <= kPi * kPi / 4 * (1 + 1e-15));
        CHECK(UnitSquareToHemisphereJacobian({(p.x + 1) / 2, (p.y + 1) / 2}) ==
              Approx(4 * SquareToHemisphereJacobian(p)).epsilon(1e-12));
    }
}

TEST_CASE("hemisphere map: round trips square→ω→square and ω→square→ω", "[bsdf]") {
    const double tol = 1e-9;
    std::vector<Vec2> points;
    // A grid through the origin, the axes, the diagonals and the boundary...
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j) points.push_back({i / 20.0, j / 20.0});
    // ...points very close to the centre, and random ones.
    for (double e : {1e-12, 1e-8, 1e-4}) {
        points.push_back({e, 0});
        points.push_back({-e, e});
        points.push_back({0, -e});
        points.push_back({e, 0.5 * e});
    }
    Rng rng(5);
    for (int i = 0; i < 10000; ++i)
        points.push_back({2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1});
    for (const Vec2& p : points) {
        const Vec3 w = SquareToHemisphere(p);
        const Vec2 q = HemisphereToSquare(w);
        INFO("p = (" << p.x << ", " << p.y << ")  w = " << w);
        CHECK(std::abs(q.x - p.x) <= tol);
        CHECK(std::abs(q.y - p.y) <= tol);
        const Vec2 uv{(p.x + 1) / 2, (p.y + 1) / 2};
        const Vec2 uv2 = HemisphereToUnitSquare(UnitSquareToHemisphere(uv));
        CHECK(std::abs(uv2.x - uv.x) <= tol);
        CHECK(std::abs(uv2.y - uv.y) <= tol);
    }

    std::vector<Vec3> dirs = {{0, 0, 1},
                              {1, 0, 0},
                              {0, 1, 0},
                              {-1, 0, 0},
                              {0, -1, 0},
                              Normalize(Vec3{1, 1, 0}),
                              Normalize(Vec3{-1, 1, 1}),
                              Normalize(Vec3{1e-9, 0, 1}),
                              Normalize(Vec3{1e-9, -1e-9, 1})};
    for (int i = 0; i < 10000; ++i) dirs.push_back(test::RandomUpper(rng));
    for (const Vec3& w : dirs) {
        const Vec3 w2 = SquareToHemisphere(HemisphereToSquare(w));
        INFO("w = " << w << "  back = " << w2);
        CHECK(Length(w2 - w) <= tol);
        CHECK(Length(UnitSquareToHemisphere(HemisphereToUnitSquare(w)) - w) <= tol);
    }
}

TEST_CASE("hemisphere map: covers exactly the upper hemisphere", "[bsdf]") {
    // Every square point maps to a unit vector with z ≥ 0; the centre to the normal; the
    // boundary ρ = 1 to the horizon; the corners to the diagonal horizon directions.
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
            const Vec2 p{-1 + 2.0 * i / n, -1 + 2.0 * j / n};
            const Vec3 w = SquareToHemisphere(p);
            INFO("p = (" << p.x << ", " << p.y << ")");
            CHECK(w.z >= 0);
            CHECK(Length(w) == Approx(1).epsilon(1e-14));
            if (i == 0 || j == 0 || i == n || j == n) CHECK(std::abs(w.z) <= 1e-15);
        }
    }
    CHECK(SquareToHemisphere({0, 0}) == Vec3{0, 0, 1});
    CHECK(Length(SquareToHemisphere({1, 1}) - Normalize(Vec3{1, 1, 0})) <= 1e-15);
    CHECK(Length(SquareToHemisphere({-1, 1}) - Normalize(Vec3{-1, 1, 0})) <= 1e-15);
    // Directions below the horizon are clamped onto the boundary (ρ = 1), never outside.
    const Vec2 below = HemisphereToSquare(Normalize(Vec3{0.3, -0.4, -0.5}));
    CHECK(std::max(std::abs(below.x), std::abs(below.y)) == Approx(1).epsilon(1e-15));
    CHECK(below.x / below.y == Approx(0.3 / -0.4).epsilon(1e-12));
}

TEST_CASE("frames are orthonormal, right-handed and invert each other", "[bsdf]") {
    Rng rng(3);
    for (int i = 0; i < 1000; ++i) {
        Vec3 n = test::RandomUpper(rng);
        if (i % 2) n = -n;  // both hemispheres, incl. the z < 0 branch of the construction
        const Vec3 tangent{rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5};
        for (const Frame& f : {Frame::FromNormal(n), Frame::FromNormalTangent(n, tangent)}) {
            INFO(f.ToString());
            CHECK(std::abs(Dot(f.s, f.t)) <= 1e-12);
            CHECK(std::abs(Dot(f.s, f.n)) <= 1e-12);
            CHECK(std::abs(Dot(f.t, f.n)) <= 1e-12);
            CHECK(Length(f.s) == Approx(1).epsilon(1e-12));
            CHECK(Length(f.t) == Approx(1).epsilon(1e-12));
            CHECK(Length(Cross(f.s, f.t) - f.n) <= 1e-12);
            const Vec3 v{rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5};
            CHECK(Length(f.FromLocal(f.ToLocal(v)) - v) <= 1e-12);
            CHECK(f.ToLocal(n).z == Approx(1).epsilon(1e-12));
        }
        // The tangent's projection into the tangent plane becomes local x.
        const Frame f = Frame::FromNormalTangent(n, tangent);
        const Vec3 projected = Normalize(tangent - n * Dot(n, tangent));
        CHECK(Length(f.s - projected) <= 1e-9);
    }
    // A tangent parallel to the normal falls back to an arbitrary tangent.
    const Frame f = Frame::FromNormalTangent({0, 0, 1}, {0, 0, 2});
    CHECK(std::abs(Dot(f.s, f.n)) <= 1e-12);
    CHECK(Length(f.s) == Approx(1).epsilon(1e-12));
}

// ---- BRDFs: pointwise properties ------------------------------------------------------------
