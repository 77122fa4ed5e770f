// glTF loader: node hierarchy transforms, the material mapping, the camera, .gltf with an
// embedded base64 buffer, a .glb container built here, dispatch, and located errors.

#include <tiny_gltf.h>
#include <catch2/catch.hpp>

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gltf_documents.h"
#include "io/png.h"
#include "scene/loader.h"
#include "test_util.h"
#include "util/math.h"

using namespace wavelux;
using nlohmann::json;
using test::SceneErrorOf;
using test::TempDir;
using namespace test::gltf;

namespace {

bool Near(const Vec3& a, const Vec3& b, double eps = 1e-5) {
    return Length(a - b) < eps;
}

bool HasVertex(const Surface& s, const Vec3& p) {
    for (int i = 0; i < s.shape.count; ++i)
        if (Near(s.shape.v[std::size_t(i)], p)) return true;
    return false;
}

const Material& MaterialNamed(const Scene& s, const std::string& name) {
    const std::int64_t i = s.FindMaterial(name);
    REQUIRE(i >= 0);
    return s.materials[std::size_t(i)];
}

void CheckTestScene(const Scene& s) {
    // Surfaces: two lamp triangles, the red triangle and its back copy.
    std::vector<const Surface*> lamp, red;
    for (const Surface& f : s.surfaces) {
        if (f.name == "lamp_quad") lamp.push_back(&f);
        if (f.name == "red_triangle" && !f.back_side) red.push_back(&f);
    }
    REQUIRE(lamp.size() == 2);
    REQUIRE(red.size() == 1);
    CHECK(s.surfaces.size() == 4);

    // Quad corners after child (T(0,1,0) R_x(90°) S(1,3,1)) then parent (T(1,2,3) R_y(90°)
    // S(2)): computed by hand.
    const Vec3 q[4] = {{1, 4, 3}, {1, 4, 1}, {7, 4, 1}, {7, 4, 3}};
    CHECK(HasVertex(*lamp[0], q[0]));
    CHECK(HasVertex(*lamp[0], q[1]));
    CHECK(HasVertex(*lamp[0], q[2]));
    CHECK(HasVertex(*lamp[1], q[0]));
    CHECK(HasVertex(*lamp[1], q[2]));
    CHECK(HasVertex(*lamp[1], q[3]));
    for (const Surface* f : lamp) {
        CHECK(f->area == Approx(6.0));
        CHECK(Near(f->normal, {0, -1, 0}));  // local +z turned downward
    }
    // Red triangle under the parent transform only.
    CHECK(HasVertex(*red[0], {1, 2, 3}));
    CHECK(HasVertex(*red[0], {1, 2, 1}));
    CHECK(HasVertex(*red[0], {1, 4, 3}));
    CHECK(red[0]->area == Approx(2.0));
    CHECK(Near(red[0]->normal, {1, 0, 0}));

    const Material& lampm = MaterialNamed(s, "lamp");
    CHECK(lampm.emission.r == Approx(4.0f));
    CHECK(lampm.emission.g == Approx(2.0f));
    CHECK(lampm.emission.b == Approx(1.0f));
    CHECK(lampm.diffuse.r == Approx(0.5f));
    CHECK_FALSE(lampm.two_sided);
    CHECK_FALSE(lampm.ggx);

    const Material& redm = MaterialNamed(s, "red");
    CHECK(redm.diffuse.r == Approx(0.8f));
    CHECK(redm.diffuse.g == Approx(0.2f));
    CHECK(redm.diffuse.b == Approx(0.1f));
    CHECK(redm.two_sided);
    CHECK(redm.emission.IsBlack());
    CHECK_FALSE(redm.ggx);

    const Material& metal = MaterialNamed(s, "metal");
    CHECK(metal.diffuse.r == Approx(0.45f));
    CHECK(metal.diffuse.g == Approx(0.3f));
    CHECK(metal.diffuse.b == Approx(0.15f));
    REQUIRE(metal.ggx);
    CHECK(metal.ggx->reflectance.r == Approx(0.45f));
    CHECK(metal.ggx->reflectance.b == Approx(0.15f));
    CHECK(metal.ggx->roughness == Approx(0.36f));

    const Material& bright = MaterialNamed(s, "bright");
    CHECK(bright.diffuse.r < 1.0f);
    CHECK(bright.diffuse.r > 0.99f);
    CHECK(HasWarning(s, "clamped"));

    REQUIRE(s.has_camera);
    CHECK(Near(s.camera.eye, {0, 1, -10}));
    CHECK(Near(s.camera.target, {0, 1, -9}));
    CHECK(Near(s.camera.up, {0, 1, 0}));
    CHECK(s.camera.fov_deg == Approx(0.8 * 180 / kPi));
    CHECK(s.camera.height == 512);
    CHECK(s.camera.width == 768);

    CHECK(HasWarning(s, "punctual lights are not supported (area emitters only)"));
    CHECK(HasWarning(s, "/meshes/1/primitives/1"));  // the LINES primitive is skipped
}

}  // namespace

TEST_CASE("glTF with an embedded buffer: hierarchy, materials, camera", "[gltf]") {
    TempDir dir;
    const std::string path = dir.Write("scene.gltf", GltfText(Payload()));
    CheckTestScene(LoadScene(path));
}

TEST_CASE("glTF with a .bin beside it", "[gltf]") {
    TempDir dir;
    WriteBinary(dir, "scene.bin", Payload());
    const std::string path = dir.Write("scene.gltf", Document("scene.bin").dump());
    CheckTestScene(LoadScene(path));
}

TEST_CASE("GLB container gives the same scene", "[gltf]") {
    TempDir dir;
    const std::string path = WriteBinary(dir, "scene.glb", Glb(Payload()));
    CheckTestScene(LoadScene(path));
}

TEST_CASE("glTF included from a JSON scene", "[gltf]") {
    TempDir dir;
    dir.Write("part.gltf", GltfText(Payload()));
    const std::string path = dir.Write("scene.json", R"({"include": ["part.gltf"]})");
    const Scene s = LoadScene(path);
    CHECK(s.surfaces.size() == 4);
    CHECK(s.FindMaterial("lamp") >= 0);
    CHECK(s.has_camera);
}

TEST_CASE("glTF without a camera gets a framing camera", "[gltf]") {
    TempDir dir;
    json doc = json::parse(GltfText(Payload()));
    doc["scenes"][0]["nodes"] = {0};
    const Scene s = LoadScene(dir.Write("nocam.gltf", doc.dump()));
    CHECK_FALSE(s.has_camera);
    const Camera f = FramingCamera(s);
    CHECK(Near(s.camera.eye, f.eye));
    CHECK(Near(s.camera.target, f.target));
}

TEST_CASE("glTF errors name the file", "[gltf]") {
    TempDir dir;
    SECTION("malformed JSON") {
        const std::string path = dir.Write("bad.gltf", "{ \"asset\": ");
        const std::string e = SceneErrorOf([&] { LoadScene(path); });
        CHECK(e.find("bad.gltf") != std::string::npos);
    }
    SECTION("truncated GLB") {
        const std::string full = Glb(Payload());
        const std::string path = WriteBinary(dir, "cut.glb", full.substr(0, 40));
        const std::string e = SceneErrorOf([&] { LoadScene(path); });
        CHECK(e.find("cut.glb") != std::string::npos);
    }
    SECTION("index out of range") {
        const std::string path = dir.Write("idx.gltf", GltfText(Payload(9)));
        const std::string e = SceneErrorOf([&] { LoadScene(path); });
        CHECK(e.find("idx.gltf") != std::string::npos);
        CHECK(e.find("/meshes/0/primitives/0/indices") != std::string::npos);
    }
    SECTION("non-finite position") {
        const std::string path = dir.Write("nan.gltf", GltfText(Payload(0, true)));
        const std::string e = SceneErrorOf([&] { LoadScene(path); });
        CHECK(e.find("nan.gltf") != std::string::npos);
        CHECK(e.find("/accessors/0") != std::string::npos);
    }
    SECTION("missing buffer file") {
        const std::string path = dir.Write("nobin.gltf", Document("missing.bin").dump());
        const std::string e = SceneErrorOf([&] { LoadScene(path); });
        CHECK(e.find("nobin.gltf") != std::string::npos);
    }
}

// ---- base-colour textures -------------------------------------------------------------

namespace {
// One triangle in z = 0 with per-vertex normals (1, 0, 1)/√2 (a NaN in the first when `nan`),
// under a node scaling x by 2; the NORMAL accessor claims `normal_count` elements of `type`.
json NormalsDocument(int normal_count = 3, const char* type = "VEC3", bool nan = false) {
    std::string b;
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float v : pos) Append(b, v);
    const float h = float(std::sqrt(0.5));
    for (int k = 0; k < 3; ++k)
        for (float v : {nan && k == 0 ? std::nanf("") : h, 0.0f, h}) Append(b, v);
    return {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", {0}}}})},
        {"nodes", json::array({{{"mesh", 0}, {"scale", {2, 1, 1}}}})},
        {"meshes",
         json::array({{{"primitives",
                        json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}}})}}})},
        {"buffers", json::array({{{"byteLength", 72},
                                  {"uri", "data:application/octet-stream;base64," + Base64(b)}}})},
        {"bufferViews", json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                     {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 36}}})},
        {"accessors", json::array({{{"bufferView", 0},
                                    {"componentType", 5126},
                                    {"count", 3},
                                    {"type", "VEC3"},
                                    {"min", {0, 0, 0}},
                                    {"max", {1, 1, 0}}},
                                   {{"bufferView", 1},
                                    {"componentType", 5126},
                                    {"count", normal_count},
                                    {"type", type}}})}};
}
}  // namespace

TEST_CASE("glTF NORMAL: shading normals under the node's inverse-transpose", "[gltf]") {
    // The node scales x by 2: normals transform by the inverse transpose, diag(1/2, 1, 1), so
    // (1, 0, 1)/√2 becomes (1, 0, 2)/√5.
    TempDir dir;
    const Scene scene = LoadScene(dir.Write("normals.gltf", NormalsDocument().dump()));
    REQUIRE(scene.surfaces.size() >= 1);
    REQUIRE(scene.surfaces[0].shading_normals >= 0);
    const Vec3 n = scene.ShadingNormal(0, {0.3, 0.3});
    CHECK(Length(n - Normalize(Vec3{1, 0, 2})) < 1e-6);
}

TEST_CASE("glTF NORMAL errors name the accessor", "[gltf][errors]") {
    TempDir dir;
    auto error = [&](const json& doc) {
        return SceneErrorOf([&] { LoadScene(dir.Write("bad_normals.gltf", doc.dump())); });
    };
    const std::string count = error(NormalsDocument(2));
    CHECK(count.find("/accessors/1: NORMAL has 2 elements, POSITION 3") != std::string::npos);
    const std::string type = error(NormalsDocument(3, "VEC2"));
    CHECK(type.find("/accessors/1: NORMAL must be a VEC3") != std::string::npos);
    const std::string nan = error(NormalsDocument(3, "VEC3", true));
    CHECK(nan.find("/accessors/1: non-finite normal at element 0") != std::string::npos);
}
