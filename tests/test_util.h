#pragma once
// Helpers shared by the test files (header-only): temporary directories, small analytic
// scenes, and the SceneError expectation.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "bsdf/hemisphere_map.h"
#include "clustering/cluster_settings.h"
#include "scene/scene.h"

#include <catch2/catch.hpp>

#include "util/error.h"
#include "util/rng.h"

namespace wavelux::test {

// Runs `f`, expects it to throw a SceneError, and returns the error's message.
template <typename F>
std::string SceneErrorOf(F&& f) {
    try {
        f();
    } catch (const SceneError& e) {
        return e.what();
    }
    FAIL("expected a SceneError");
    return {};
}

// A fresh directory under /tmp, removed when the object goes out of scope.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    const std::filesystem::path& path() const { return path_; }
    std::string File(const std::string& name) const { return (path_ / name).string(); }
    // Writes `contents` to `name` inside the directory and returns its path.
    std::string Write(const std::string& name, const std::string& contents) const;

  private:
    std::filesystem::path path_;
};

Material MakeMaterial(const std::string& name, float rho, float emission = 0);
// Uniform on the upper hemisphere, strictly above the horizon.
inline Vec3 RandomUpper(Rng& rng) {
    const double z = 1 - rng.Uniform(), phi = 2 * std::numbers::pi * rng.Uniform();
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
}

// Midpoint rule on an n × n grid over Christensen's square [−1, 1]²: calls g(ω, dω) with
// dω = J dx dy (bsdf/hemisphere_map.h).
template <typename G>
void ForEachQuadraturePoint(int n, G&& g) {
    const double h = 2.0 / n;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const Vec2 p{-1 + (i + 0.5) * h, -1 + (j + 0.5) * h};
            g(SquareToHemisphere(p), SquareToHemisphereJacobian(p) * h * h);
        }
    }
}

// Howell C-11: the form factor between directly opposed parallel a×b rectangles at distance c.
double HowellParallel(double a, double b, double c);
// The cluster transfer named "isotropic" or "oriented" (the tests' parameter lists).
inline ClusterTransfer ClusterTransferNamed(std::string_view name) {
    return name == "isotropic" ? ClusterTransfer::Isotropic : ClusterTransfer::Oriented;
}

// Axis-aligned box [lo, hi] with inward-facing walls (a closed enclosure), one material.
void AddClosedBox(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
                  const std::string& name = "wall");
// Axis-aligned box with outward-facing faces (a solid block).
void AddBlock(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
              const std::string& name = "block");

// ---- implementation ----

inline double HowellParallel(double a, double b, double c) {
    const double X = a / c, Y = b / c;
    const double X2 = X * X, Y2 = Y * Y;
    return 2 / (std::numbers::pi * X * Y) *
           (std::log(std::sqrt((1 + X2) * (1 + Y2) / (1 + X2 + Y2))) +
            X * std::sqrt(1 + Y2) * std::atan(X / std::sqrt(1 + Y2)) +
            Y * std::sqrt(1 + X2) * std::atan(Y / std::sqrt(1 + X2)) - X * std::atan(X) -
            Y * std::atan(Y));
}

inline TempDir::TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "wavelux_test_XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
}

inline TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

inline std::string TempDir::Write(const std::string& name, const std::string& contents) const {
    const std::string p = File(name);
    std::ofstream out(p, std::ios::binary);
    out << contents;
    return p;
}

inline Material MakeMaterial(const std::string& name, float rho, float emission) {
    Material m;
    m.name = name;
    m.diffuse = Rgb(rho);
    m.emission = Rgb(emission);
    return m;
}

namespace detail {
// The six faces of [lo, hi], each with its vertices counter-clockwise seen from outside.
inline std::vector<std::vector<Vec3>> BoxFaces(const Vec3& a, const Vec3& b) {
    return {
        {{a.x, a.y, a.z}, {a.x, a.y, b.z}, {a.x, b.y, b.z}, {a.x, b.y, a.z}},  // -x
        {{b.x, a.y, a.z}, {b.x, b.y, a.z}, {b.x, b.y, b.z}, {b.x, a.y, b.z}},  // +x
        {{a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, a.y, b.z}, {a.x, a.y, b.z}},  // -y
        {{a.x, b.y, a.z}, {a.x, b.y, b.z}, {b.x, b.y, b.z}, {b.x, b.y, a.z}},  // +y
        {{a.x, a.y, a.z}, {a.x, b.y, a.z}, {b.x, b.y, a.z}, {b.x, a.y, a.z}},  // -z
        {{a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}},  // +z
    };
}
}  // namespace detail

inline void AddClosedBox(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
                         const std::string& name) {
    int i = 0;
    for (auto f : detail::BoxFaces(lo, hi)) {
        std::swap(f[1], f[3]);  // face inward
        scene.AddPolygon(f, material, name + std::to_string(i++), {"test", 0, {}});
    }
}

inline void AddBlock(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
                     const std::string& name) {
    int i = 0;
    for (const auto& f : detail::BoxFaces(lo, hi))
        scene.AddPolygon(f, material, name + std::to_string(i++), {"test", 0, {}});
}

// A wall of n × n quads spanning the rectangle o + s·u + t·v (s, t ∈ [0, 1]), facing u × v.
inline void AddGridWall(Scene& scene, const Vec3& o, const Vec3& u, const Vec3& v, int n,
                        std::uint32_t material, const std::string& name) {
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3 a = o + u * (double(i) / n) + v * (double(j) / n);
            const Vec3 du = u / double(n), dv = v / double(n);
            scene.AddPolygon({a, a + du, a + du + dv, a + dv}, material,
                             name + std::to_string(i * n + j), {"test", 0, {}});
        }
}

// A closed room [0, 4]³ of inward-facing walls, each an n × n grid, with `blocks` solid boxes
// of random size inside. Returns the scene unfinalized.
inline Scene GridRoom(int n, int blocks, std::uint32_t wall_material, std::uint32_t block_material,
                      Scene s, std::uint64_t seed) {
    const double L = 4;
    const Vec3 X{L, 0, 0}, Y{0, L, 0}, Z{0, 0, L};
    AddGridWall(s, {0, 0, 0}, Y, Z, n, wall_material, "x0_");  // faces +x
    AddGridWall(s, {L, 0, 0}, Z, Y, n, wall_material, "x1_");  // faces −x
    AddGridWall(s, {0, 0, 0}, Z, X, n, wall_material, "y0_");  // faces +y
    AddGridWall(s, {0, L, 0}, X, Z, n, wall_material, "y1_");  // faces −y
    AddGridWall(s, {0, 0, 0}, X, Y, n, wall_material, "z0_");  // faces +z
    AddGridWall(s, {0, 0, L}, Y, X, n, wall_material, "z1_");  // faces −z
    Rng rng(seed);
    for (int b = 0; b < blocks; ++b) {
        const Vec3 size{0.2 + 0.4 * rng.Uniform(), 0.2 + 0.4 * rng.Uniform(),
                        0.2 + 0.4 * rng.Uniform()};
        const Vec3 lo{0.3 + (L - 0.6 - size.x) * rng.Uniform(),
                      0.0 + (L - 0.3 - size.y) * rng.Uniform(),
                      0.3 + (L - 0.6 - size.z) * rng.Uniform()};
        AddBlock(s, lo + Vec3{0, 0.05, 0}, lo + Vec3{0, 0.05, 0} + size, block_material,
                 "block" + std::to_string(b) + "_");
    }
    return s;
}

}  // namespace wavelux::test
