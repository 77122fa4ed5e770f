// The binary glTF export, read back independently (GLB container, JSON, accessors decoded by
// hand): the tone curve in COLOR_0, linear radiance in _RADIANCE, unlit materials, one mesh per
// surface name, the camera's pose and lens, primitives split at a vertex limit.

#include <catch2/catch.hpp>

#include <meshoptimizer.h>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>

#include "basis/basis.h"
#include "render/gltf_export.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "util/error.h"

using namespace wavelux;
using json = nlohmann::json;

namespace {

struct Glb {
    json doc;
    std::string bin;
};

Glb Parse(const std::string& glb) {
    auto u32 = [&](std::size_t at) {
        std::uint32_t x;
        std::memcpy(&x, glb.data() + at, 4);
        return x;
    };
    REQUIRE(glb.size() >= 20);
    REQUIRE(u32(0) == 0x46546C67);
    REQUIRE(u32(4) == 2);
    REQUIRE(u32(8) == glb.size());
    const std::uint32_t json_length = u32(12);
    REQUIRE(u32(16) == 0x4E4F534A);
    REQUIRE(json_length % 4 == 0);
    Glb out;
    out.doc = json::parse(glb.substr(20, json_length));
    const std::size_t bin_at = 20 + json_length;
    if (bin_at < glb.size()) {
        REQUIRE(u32(bin_at + 4) == 0x004E4942);
        out.bin = glb.substr(bin_at + 8, u32(bin_at));
        REQUIRE(out.bin.size() % 4 == 0);
    }
    return out;
}

// Element `i` of accessor `a`, component `c`, as a double (normalized integers scaled).
double Read(const Glb& g, std::size_t a, std::size_t i, int c) {
    const json& acc = g.doc["accessors"][a];
    const json& view = g.doc["bufferViews"][acc["bufferView"].get<std::size_t>()];
    const int type = acc["componentType"];
    const std::size_t size = type == 5126 || type == 5125 ? 4 : 2;
    const std::size_t comps = acc["type"] == "SCALAR" ? 1 : (acc["type"] == "VEC3" ? 3 : 4);
    const std::size_t stride = view.value("byteStride", comps * size);
    REQUIRE(i < acc["count"].get<std::size_t>());
    const std::size_t at = view["byteOffset"].get<std::size_t>() +
                           acc.value("byteOffset", std::size_t(0)) + i * stride +
                           std::size_t(c) * size;
    REQUIRE(at + size <=
            view["byteOffset"].get<std::size_t>() + view["byteLength"].get<std::size_t>());
    if (type == 5126) {
        float f;
        std::memcpy(&f, g.bin.data() + at, 4);
        return f;
    }
    if (type == 5125) {
        std::uint32_t u;
        std::memcpy(&u, g.bin.data() + at, 4);
        return u;
    }
    std::uint16_t u;
    std::memcpy(&u, g.bin.data() + at, 2);
    return acc.value("normalized", false) ? u / 65535.0 : u;
}

struct Room {
    Scene scene;
    std::unique_ptr<RadiositySystem> system;
};

// A closed room (faces "room0".."room5") with radiosity B = 2π·(1, 0.25, 4) everywhere, so
// L = (2, 0.5, 8) at every vertex.
std::unique_ptr<Room> UniformRoom(int splits) {
    auto r = std::make_unique<Room>();
    r->scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    test::AddClosedBox(r->scene, {0, 0, 0}, {2, 2, 2}, 0, "room");
    r->scene.camera.eye = {1, 1, 0.2};
    r->scene.camera.target = {1, 1.5, 2};
    r->scene.camera.up = {0, 1, 0};
    r->scene.camera.fov_deg = 70;
    r->scene.camera.width = 40;
    r->scene.camera.height = 30;
    r->scene.Finalize();
    r->system = std::make_unique<RadiositySystem>(r->scene, MakeBasis("haar"));
    Hierarchy& h = r->system->hierarchy();
    for (int k = 0; k < splits; ++k) {
        const std::size_t n = h.size();
        for (NodeId id = 0; id < n; ++id)
            if (h.node(id).IsLeaf()) h.Subdivide(id);
    }
    r->system->SyncSolutionSize();
    const float b[3] = {1.0f, 0.25f, 4.0f};
    for (NodeId n = 0; n < h.size(); ++n)
        for (int c = 0; c < 3; ++c)
            r->system->solution().Bc(n, c)[0] = float(2 * std::numbers::pi) * b[c];
    return r;
}

}  // namespace

TEST_CASE("glTF export: tone curve, radiance, unlit materials, names", "[gltf]") {
    auto room = UniformRoom(1);
    GltfExportSettings settings;
    settings.exposure = -2;  // COLOR_0 = clamp(L / 4): (0.5, 0.125, 1 — clamped from 2)
    GltfExportSummary summary;
    const Glb g = Parse(BuildGlb(*room->system, room->scene.camera, settings, nullptr, &summary));
    CHECK(g.doc["asset"]["version"] == "2.0");
    CHECK(g.doc["extensionsUsed"] == json({"KHR_materials_unlit"}));
    REQUIRE(g.doc["materials"].size() == 1);
    CHECK(g.doc["materials"][0]["name"] == "grey");
    CHECK(g.doc["materials"][0]["extensions"].contains("KHR_materials_unlit"));
    CHECK(summary.cells == 6 * 4);
    CHECK(summary.triangles == 6 * 4 * 2);
    CHECK(summary.vertices == 6 * 9);  // one 3 × 3 grid per face
    CHECK(summary.meshes == 6);
    REQUIRE(g.doc["meshes"].size() == 6);
    for (int m = 0; m < 6; ++m) {
        CHECK(g.doc["meshes"][m]["name"] == "room" + std::to_string(m));
        const json& prim = g.doc["meshes"][m]["primitives"][0];
        const std::size_t pos = prim["attributes"]["POSITION"], col = prim["attributes"]["COLOR_0"],
                          rad = prim["attributes"]["_RADIANCE"], idx = prim["indices"];
        const std::size_t count = g.doc["accessors"][pos]["count"];
        REQUIRE(count == 9);
        for (std::size_t i = 0; i < count; ++i) {
            CHECK(Read(g, rad, i, 0) == Approx(2.0).epsilon(1e-6));
            CHECK(Read(g, rad, i, 1) == Approx(0.5).epsilon(1e-6));
            CHECK(Read(g, rad, i, 2) == Approx(8.0).epsilon(1e-6));
            CHECK(Read(g, col, i, 0) == Approx(0.5).margin(1.0 / 65535));
            CHECK(Read(g, col, i, 1) == Approx(0.125).margin(1.0 / 65535));
            CHECK(Read(g, col, i, 2) == 1.0);
            CHECK(Read(g, col, i, 3) == 1.0);
            for (int c = 0; c < 3; ++c) {
                // Inside the accessor's bounds, which the format requires.
                CHECK(Read(g, pos, i, c) >= g.doc["accessors"][pos]["min"][c].get<double>());
                CHECK(Read(g, pos, i, c) <= g.doc["accessors"][pos]["max"][c].get<double>());
            }
        }
        for (std::size_t i = 0; i < g.doc["accessors"][idx]["count"].get<std::size_t>(); ++i)
            CHECK(Read(g, idx, i, 0) < double(count));
    }
}

TEST_CASE("glTF export: the camera's pose and lens", "[gltf]") {
    auto room = UniformRoom(0);
    const Camera& cam = room->scene.camera;
    const Glb g = Parse(BuildGlb(*room->system, cam, {}, nullptr));
    REQUIRE(g.doc["cameras"].size() == 1);
    const json& lens = g.doc["cameras"][0]["perspective"];
    CHECK(lens["yfov"].get<double>() == Approx(70 * std::numbers::pi / 180));
    CHECK(lens["aspectRatio"].get<double>() == Approx(40.0 / 30.0));
    CHECK(lens["znear"].get<double>() > 0);
    CHECK(lens["zfar"].get<double>() > 2 * std::sqrt(12.0));  // the whole room is in range
    const json* node = nullptr;
    for (const json& n : g.doc["nodes"])
        if (n.contains("camera")) node = &n;
    REQUIRE(node != nullptr);
    for (int c = 0; c < 3; ++c)
        CHECK((*node)["translation"][c].get<double>() == Approx(cam.eye[c]));
    // glTF cameras look along their local −Z with +Y up: the rotation must carry −Z to the
    // view direction and +Y into the plane of the view direction and the camera's up.
    const double x = (*node)["rotation"][0], y = (*node)["rotation"][1], z = (*node)["rotation"][2],
                 w = (*node)["rotation"][3];
    CHECK(x * x + y * y + z * z + w * w == Approx(1.0));
    auto rotate = [&](const Vec3& v) {
        const Vec3 q{x, y, z};
        const Vec3 t = Cross(q, v) * 2.0;
        return v + t * w + Cross(q, t);
    };
    const Vec3 forward = Normalize(cam.target - cam.eye);
    const Vec3 view = rotate({0, 0, -1});
    for (int c = 0; c < 3; ++c) CHECK(view[c] == Approx(forward[c]).margin(1e-9));
    const Vec3 up = rotate({0, 1, 0});
    CHECK(Dot(up, forward) == Approx(0).margin(1e-9));
    CHECK(Dot(up, cam.up) > 0);
    CHECK(Dot(Cross(forward, cam.up), up) == Approx(0).margin(1e-9));
}

TEST_CASE("glTF export splits primitives at the vertex limit", "[gltf]") {
    // Six faces of one name and material, 25 vertices each (two uniform splits): one primitive
    // when unlimited, three of two faces each at a limit of 60 vertices, with the same mesh.
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    int line = 0;
    for (auto f : test::detail::BoxFaces({0, 0, 0}, {1, 1, 1})) {
        std::swap(f[1], f[3]);
        scene.AddPolygon(f, 0, "walls", {"test", ++line, {}});
    }
    scene.Finalize();
    RadiositySystem system(scene, MakeBasis("haar"));
    Hierarchy& h = system.hierarchy();
    for (int k = 0; k < 2; ++k) {
        const std::size_t n = h.size();
        for (NodeId id = 0; id < n; ++id)
            if (h.node(id).IsLeaf()) h.Subdivide(id);
    }
    system.SyncSolutionSize();
    GltfExportSummary whole, split;
    BuildGlb(system, scene.camera, {}, nullptr, &whole);
    GltfExportSettings limited;
    limited.max_primitive_vertices = 60;
    const Glb g = Parse(BuildGlb(system, scene.camera, limited, nullptr, &split));
    CHECK(whole.primitives == 1);
    CHECK(split.primitives == 3);
    CHECK(split.vertices == whole.vertices);
    CHECK(split.triangles == whole.triangles);
    REQUIRE(g.doc["meshes"].size() == 1);
    CHECK(g.doc["meshes"][0]["name"] == "walls");
    REQUIRE(g.doc["meshes"][0]["primitives"].size() == 3);
    for (const json& prim : g.doc["meshes"][0]["primitives"]) {
        const std::size_t pos = prim["attributes"]["POSITION"], idx = prim["indices"];
        const std::size_t count = g.doc["accessors"][pos]["count"];
        CHECK(count == 50);
        for (std::size_t k = 0; k < g.doc["accessors"][idx]["count"].get<std::size_t>(); ++k)
            REQUIRE(Read(g, idx, k, 0) < double(count));
    }
}

TEST_CASE("glTF export: meshopt-compressed views decode to the plain ones", "[gltf]") {
    // EXT_meshopt_compression: every vertex and index view, decoded with meshoptimizer's own
    // decoders, must give back the plain export's bytes exactly (the codecs are lossless; the
    // index codec may rotate a triangle's corners, which keeps the triangle), and
    // the views must describe that decoded layout in the data-less fallback buffer.
    auto room = UniformRoom(2);
    Hierarchy& h = room->system->hierarchy();
    for (NodeId n = 0; n < h.size(); ++n)  // varied values, so the codecs have work to do
        for (int c = 0; c < 3; ++c) room->system->solution().Bc(n, c)[0] = float(1 + 0.37 * n + c);
    GltfExportSettings plain, packed;
    plain.compression = GltfCompression::None;
    packed.compression = GltfCompression::Meshopt;
    const Glb a = Parse(BuildGlb(*room->system, room->scene.camera, plain, nullptr));
    const Glb b = Parse(BuildGlb(*room->system, room->scene.camera, packed, nullptr));
    CHECK(!a.doc.contains("extensionsRequired"));
    REQUIRE(b.doc["extensionsRequired"] == json({"EXT_meshopt_compression"}));
    REQUIRE(b.doc["buffers"].size() == 2);
    CHECK(b.doc["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"] == true);
    CHECK(b.doc["buffers"][1]["byteLength"] == a.bin.size());
    CHECK(b.bin.size() < a.bin.size());
    CHECK(b.doc["accessors"] == a.doc["accessors"]);
    REQUIRE(b.doc["bufferViews"].size() == a.doc["bufferViews"].size());
    for (std::size_t v = 0; v < a.doc["bufferViews"].size(); ++v) {
        const json& view = b.doc["bufferViews"][v];
        CHECK(view["buffer"] == 1);
        CHECK(view["byteOffset"] == a.doc["bufferViews"][v]["byteOffset"]);
        const json& ext = view["extensions"]["EXT_meshopt_compression"];
        const std::size_t count = ext["count"], stride = ext["byteStride"];
        const std::size_t offset = ext["byteOffset"], length = ext["byteLength"];
        REQUIRE(offset + length <= b.bin.size());
        std::string decoded(count * stride, '\0');
        const auto* src = reinterpret_cast<const unsigned char*>(b.bin.data() + offset);
        const int rc = ext["mode"] == "TRIANGLES"
                           ? meshopt_decodeIndexBuffer(decoded.data(), count, stride, src, length)
                           : meshopt_decodeVertexBuffer(decoded.data(), count, stride, src, length);
        REQUIRE(rc == 0);
        const std::size_t plain_offset = a.doc["bufferViews"][v]["byteOffset"];
        const std::string want = a.bin.substr(plain_offset, count * stride);
        if (ext["mode"] == "TRIANGLES") {
            // The index codec may rotate a triangle's corners (keeping its winding).
            REQUIRE(stride == 4);
            std::vector<std::uint32_t> got(count), ref(count);
            std::memcpy(got.data(), decoded.data(), count * 4);
            std::memcpy(ref.data(), want.data(), count * 4);
            int different = 0;
            for (std::size_t t = 0; t < count; t += 3) {
                bool same = false;
                for (int r = 0; r < 3; ++r)
                    same = same || (got[t] == ref[t + r] && got[t + 1] == ref[t + (r + 1) % 3] &&
                                    got[t + 2] == ref[t + (r + 2) % 3]);
                if (!same) ++different;
            }
            CHECK(different == 0);
        } else {
            CHECK((decoded == want));
        }
    }
}
