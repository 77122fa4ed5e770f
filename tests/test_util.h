#pragma once
// Helpers shared by the test files (header-only): temporary directories, small analytic
// scenes, and the SceneError expectation.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/scene.h"

#include <catch2/catch.hpp>

#include "util/error.h"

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

// Axis-aligned box [lo, hi] with inward-facing walls (a closed enclosure), one material.
void AddClosedBox(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
                  const std::string& name = "wall");
// Axis-aligned box with outward-facing faces (a solid block).
void AddBlock(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
              const std::string& name = "block");

// ---- implementation ----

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

}  // namespace wavelux::test
