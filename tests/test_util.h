#pragma once
// Helpers shared by the test files: temporary directories and small analytic scenes.

#include <filesystem>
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

}  // namespace wavelux::test
