#include "test_util.h"

#include <cstdlib>
#include <fstream>

namespace wavelux::test {

TempDir::TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "wavelux_test_XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& contents) const {
    const std::string p = File(name);
    std::ofstream out(p, std::ios::binary);
    out << contents;
    return p;
}

Material MakeMaterial(const std::string& name, float rho, float emission) {
    Material m;
    m.name = name;
    m.diffuse = Rgb(rho);
    m.emission = Rgb(emission);
    return m;
}

namespace {
// The six faces of [lo, hi], each with its vertices counter-clockwise seen from outside.
std::vector<std::vector<Vec3>> BoxFaces(const Vec3& a, const Vec3& b) {
    return {
        {{a.x, a.y, a.z}, {a.x, a.y, b.z}, {a.x, b.y, b.z}, {a.x, b.y, a.z}},  // -x
        {{b.x, a.y, a.z}, {b.x, b.y, a.z}, {b.x, b.y, b.z}, {b.x, a.y, b.z}},  // +x
        {{a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, a.y, b.z}, {a.x, a.y, b.z}},  // -y
        {{a.x, b.y, a.z}, {a.x, b.y, b.z}, {b.x, b.y, b.z}, {b.x, b.y, a.z}},  // +y
        {{a.x, a.y, a.z}, {a.x, b.y, a.z}, {b.x, b.y, a.z}, {b.x, a.y, a.z}},  // -z
        {{a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}},  // +z
    };
}
}  // namespace

void AddClosedBox(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
                  const std::string& name) {
    int i = 0;
    for (auto f : BoxFaces(lo, hi)) {
        std::swap(f[1], f[3]);  // face inward
        scene.AddPolygon(f, material, name + std::to_string(i++), {"test", 0, {}});
    }
}

void AddBlock(Scene& scene, const Vec3& lo, const Vec3& hi, std::uint32_t material,
              const std::string& name) {
    int i = 0;
    for (const auto& f : BoxFaces(lo, hi))
        scene.AddPolygon(f, material, name + std::to_string(i++), {"test", 0, {}});
}

}  // namespace wavelux::test
