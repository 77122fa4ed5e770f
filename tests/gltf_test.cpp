// glTF loader: node hierarchy transforms, the material mapping, the camera, .gltf with an
// embedded base64 buffer, a .glb container built here, dispatch, and located errors.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/loader.h"
#include "test_util.h"

using namespace wavelux;
using nlohmann::json;
using test::SceneErrorOf;
using test::TempDir;

namespace {

constexpr double kPi = 3.14159265358979323846;

template <typename T>
void Append(std::string& bytes, const T& v) {
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    bytes.append(raw, sizeof(T));
}

std::string Base64(const std::string& in) {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const unsigned v = unsigned(std::uint8_t(in[i])) << 16 |
                           unsigned(std::uint8_t(in[i + 1])) << 8 | std::uint8_t(in[i + 2]);
        for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
    }
    if (i < in.size()) {
        unsigned v = unsigned(std::uint8_t(in[i])) << 16;
        if (i + 1 < in.size()) v |= unsigned(std::uint8_t(in[i + 1])) << 8;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// Binary payload: quad positions (4 × VEC3 float, offset 0), quad indices (6 × uint16,
// offset 48), triangle positions (3 × VEC3 float, offset 60); 96 bytes.
std::string Payload(std::uint16_t bad_index = 0, bool nan_position = false) {
    std::string b;
    const float quad[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float f : quad) Append(b, f);
    if (nan_position) {
        const float nan = std::nanf("");
        std::memcpy(&b[4], &nan, sizeof nan);
    }
    const std::uint16_t idx[6] = {0, 1, 2, 0, 2, std::uint16_t(bad_index ? bad_index : 3)};
    for (std::uint16_t i : idx) Append(b, i);
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float f : tri) Append(b, f);
    return b;
}

// The test document; `uri` empty means the buffer is the GLB binary chunk.
json Document(const std::string& uri) {
    const double h = std::sqrt(0.5);
    json buffer = {{"byteLength", 96}};
    if (!uri.empty()) buffer["uri"] = uri;
    return json{
        {"asset", {{"version", "2.0"}}},
        {"extensionsUsed", {"KHR_materials_emissive_strength", "KHR_lights_punctual"}},
        {"extensions",
         {{"KHR_lights_punctual",
           {{"lights", json::array({{{"type", "point"}, {"color", {1, 1, 1}}}})}}}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", {0, 2}}}})},
        {"nodes", json::array({
                      {{"name", "parent"},
                       {"translation", {1, 2, 3}},
                       {"rotation", {0, h, 0, h}},  // 90° about +y
                       {"scale", {2, 2, 2}},
                       {"mesh", 1},
                       {"children", {1}}},
                      {{"name", "child"},
                       {"translation", {0, 1, 0}},
                       {"rotation", {h, 0, 0, h}},  // 90° about +x
                       {"scale", {1, 3, 1}},
                       {"mesh", 0}},
                      {{"name", "eye"},
                       {"translation", {0, 1, -10}},
                       {"rotation", {0, 1, 0, 0}},  // 180° about +y: looks down +z
                       {"camera", 0}},
                  })},
        {"cameras",
         json::array({{{"type", "perspective"},
                       {"perspective", {{"yfov", 0.8}, {"aspectRatio", 1.5}, {"znear", 0.1}}}}})},
        {"meshes",
         json::array({
             {{"name", "lamp_quad"},
              {"primitives",
               json::array(
                   {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}})}},
             {{"name", "red_triangle"},
              {"primitives", json::array({{{"attributes", {{"POSITION", 2}}}, {"material", 1}},
                                          {{"attributes", {{"POSITION", 2}}}, {"mode", 1}}})}},
         })},
        {"materials",
         json::array({
             {{"name", "lamp"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0}}},
              {"emissiveFactor", {1, 0.5, 0.25}},
              {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}},
             {{"name", "red"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {0.8, 0.2, 0.1, 1}}, {"metallicFactor", 0}}},
              {"doubleSided", true}},
             {{"name", "metal"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {0.9, 0.6, 0.3, 1}},
                {"metallicFactor", 0.5},
                {"roughnessFactor", 0.6}}}},
             {{"name", "bright"},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {1.2, 0.5, 0.5, 1}}, {"metallicFactor", 0}}}},
         })},
        {"buffers", json::array({buffer})},
        {"bufferViews", json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                                     {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 12}},
                                     {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 36}}})},
        {"accessors",
         json::array(
             {{{"bufferView", 0},
               {"componentType", 5126},
               {"count", 4},
               {"type", "VEC3"},
               {"min", {0, 0, 0}},
               {"max", {1, 1, 0}}},
              {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
              {{"bufferView", 2},
               {"componentType", 5126},
               {"count", 3},
               {"type", "VEC3"},
               {"min", {0, 0, 0}},
               {"max", {1, 1, 0}}}})},
    };
}

std::string GltfText(const std::string& payload) {
    return Document("data:application/octet-stream;base64," + Base64(payload)).dump(1);
}

std::string Glb(const std::string& payload) {
    std::string js = Document("").dump();
    while (js.size() % 4) js += ' ';
    std::string bin = payload;
    while (bin.size() % 4) bin += '\0';
    std::string out;
    Append(out, std::uint32_t(0x46546C67));  // "glTF"
    Append(out, std::uint32_t(2));
    Append(out, std::uint32_t(12 + 8 + js.size() + 8 + bin.size()));
    Append(out, std::uint32_t(js.size()));
    Append(out, std::uint32_t(0x4E4F534A));  // "JSON"
    out += js;
    Append(out, std::uint32_t(bin.size()));
    Append(out, std::uint32_t(0x004E4942));  // "BIN\0"
    out += bin;
    return out;
}

std::string WriteBinary(const TempDir& dir, const std::string& name, const std::string& bytes) {
    const std::string path = dir.File(name);
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path;
}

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

bool HasWarning(const Scene& s, const std::string& part) {
    for (const auto& w : s.warnings)
        if (w.find(part) != std::string::npos) return true;
    return false;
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
