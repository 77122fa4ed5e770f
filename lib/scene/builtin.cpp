// Built-in scenes and the loader dispatch.

#include <fmt/format.h>
#include <filesystem>

#include "scene/loader.h"
#include "util/math.h"

namespace wavelux {
namespace {

Material Diffuse(const char* name, Rgb rho) {
    Material m;
    m.name = name;
    m.diffuse = rho;
    m.origin = {"builtin:cornell", 0, {}};
    return m;
}

// Orients a surface so its normal points toward (inward = true) or away from `center`.
std::vector<Vec3> Oriented(std::vector<Vec3> v, const Vec3& center, bool toward) {
    const Polygon p = Polygon::Quad(v[0], v[1], v[2], v[3]);
    const bool faces = Dot(p.Normal(), center - p.Centroid()) > 0;
    if (faces != toward) std::swap(v[1], v[3]);
    return v;
}

}  // namespace

Camera FramingCamera(const Scene& scene) {
    Camera cam;
    const Bounds3 b = scene.Bounds();
    if (b.Empty()) return cam;
    const Vec3 c = b.Center();
    const double radius = 0.5 * Length(b.Diagonal());
    const double dist = radius / std::tan(0.5 * cam.fov_deg * kPi / 180.0);
    cam.target = c;
    cam.eye = c - Vec3{0, 0, dist * 1.05 + 0.5 * b.Diagonal().z};
    cam.up = {0, 1, 0};
    return cam;
}

Camera FramingCameraZUp(const Scene& scene) {
    Camera cam;
    const Bounds3 b = scene.Bounds();
    if (b.Empty()) return cam;
    const Vec3 c = b.Center(), d = b.Diagonal();
    cam.fov_deg = 45;
    const double radius = 0.5 * Length(d);
    const double dist =
        std::max(radius / std::sin(0.5 * cam.fov_deg * kPi / 180.0), 0.5 * d.y + 1e-3 * radius);
    cam.eye = {c.x, c.y - dist, c.z};
    cam.target = c;
    cam.up = {0, 0, 1};
    // Clipped just past the bounds' front face, so a closed room is seen from inside.
    cam.near_clip = dist - 0.5 * d.y + 0.01 * d.y;
    return cam;
}

std::vector<std::string> BuiltinSceneNames() {
    return {"builtin:cornell", "builtin:cornell-glossy"};
}

Scene BuiltinCornellBox() {
    return BuiltinCornellBox(false);
}

Scene BuiltinCornellBox(bool glossy) {
    Scene s;
    s.source = glossy ? "builtin:cornell-glossy" : "builtin:cornell";
    const std::uint32_t white = s.AddMaterial(Diffuse("white", {0.73f, 0.73f, 0.73f}));
    // The glossy variant: a modified-Phong floor and a Ward-glossy tall block (Christensen's
    // test materials are of this kind: ρd = ρs = 0.5, α = 0.2; these are a little sharper).
    std::uint32_t floor_material = white, tall_material = white;
    if (glossy) {
        Material floor = Diffuse("phong_floor", {0.25f, 0.25f, 0.25f});
        floor.phong = PhongLobe{{0.65f, 0.65f, 0.65f}, 80.0f};
        floor_material = s.AddMaterial(std::move(floor));
        Material ward = Diffuse("ward_block", {0.35f, 0.35f, 0.35f});
        ward.ward = WardLobe{{0.45f, 0.45f, 0.45f}, 0.1f, 0.1f, {1, 0, 0}};
        tall_material = s.AddMaterial(std::move(ward));
    }
    const std::uint32_t red = s.AddMaterial(Diffuse("red", {0.63f, 0.06f, 0.04f}));
    const std::uint32_t green = s.AddMaterial(Diffuse("green", {0.15f, 0.48f, 0.09f}));
    Material light = Diffuse("light", {0.78f, 0.78f, 0.78f});
    light.emission = {17.0f, 12.0f, 4.0f};
    const std::uint32_t lamp = s.AddMaterial(std::move(light));

    const SourceLocation at{"builtin:cornell", 0, {}};
    const Vec3 room{278, 274.4, 279.6};
    auto wall = [&](const char* name, std::vector<Vec3> v, std::uint32_t m) {
        s.AddPolygon(Oriented(std::move(v), room, true), m, name, at);
    };
    // The classic Cornell box measurements (millimetres); the open side faces −z.
    wall("floor", {{552.8, 0, 0}, {0, 0, 0}, {0, 0, 559.2}, {549.6, 0, 559.2}}, floor_material);
    wall("ceiling", {{556, 548.8, 0}, {556, 548.8, 559.2}, {0, 548.8, 559.2}, {0, 548.8, 0}},
         white);
    wall("back_wall", {{549.6, 0, 559.2}, {0, 0, 559.2}, {0, 548.8, 559.2}, {556, 548.8, 559.2}},
         white);
    wall("right_wall", {{0, 0, 559.2}, {0, 0, 0}, {0, 548.8, 0}, {0, 548.8, 559.2}}, green);
    wall("left_wall", {{552.8, 0, 0}, {549.6, 0, 559.2}, {556, 548.8, 559.2}, {556, 548.8, 0}},
         red);
    // The light sits just below the ceiling so the two are not coplanar.
    wall("light", {{343, 548.7, 227}, {343, 548.7, 332}, {213, 548.7, 332}, {213, 548.7, 227}},
         lamp);

    auto block = [&](const char* name, const std::vector<std::vector<Vec3>>& faces,
                     std::uint32_t material) {
        Vec3 c{};
        int n = 0;
        for (const auto& f : faces)
            for (const Vec3& v : f) c += v, ++n;
        c = c / double(n);
        for (const auto& f : faces) s.AddPolygon(Oriented(f, c, false), material, name, at);
    };
    block("short_block",
          {{{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}},
           {{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}},
           {{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}},
           {{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}},
           {{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}}},
          white);
    block("tall_block",
          {{{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}},
           {{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}},
           {{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}},
           {{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}},
           {{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}}},
          tall_material);
    s.camera = Camera{};  // eye (278, 273, −800) looking at +z, 39.3° vertical field of view
    s.has_camera = true;
    s.Finalize();
    return s;
}

Scene LoadScene(const std::string& spec, const SceneLimits& limits) {
    if (spec.empty() || spec == "builtin:cornell") return BuiltinCornellBox(false);
    if (spec == "builtin:cornell-glossy") return BuiltinCornellBox(true);
    if (spec.rfind("builtin:", 0) == 0) {
        std::string names;
        for (const auto& n : BuiltinSceneNames()) names += (names.empty() ? "" : ", ") + n;
        throw SceneError({spec, 0, {}},
                         fmt::format("unknown built-in scene (available: {})", names));
    }
    namespace fs = std::filesystem;
    if (!fs::exists(spec)) throw SceneError({spec, 0, {}}, "file does not exist");
    if (fs::is_directory(spec)) throw SceneError({spec, 0, {}}, "is a directory, not a scene file");
    std::string ext = fs::path(spec).extension().string();
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".json") return LoadJsonScene(spec, limits);
    // File formats loaded into a fresh scene, finalized, and given a camera if they lack one.
    using Loader = void (*)(const std::string&, Scene&);
    using CameraFor = Camera (*)(const Scene&);
    auto load_file = [&](Loader load, CameraFor camera) {
        Scene scene;
        scene.source = spec;
        scene.max_surfaces = limits.max_surfaces;
        load(spec, scene);
        scene.Finalize();
        if (!scene.has_camera) scene.camera = camera(scene);
        return scene;
    };
    if (ext == ".obj") return load_file(LoadObjInto, FramingCamera);
    if (ext == ".mgf")
        return load_file([](const std::string& p, Scene& s) { LoadMgfInto(p, s); },
                         FramingCameraZUp);
    if (ext == ".gltf" || ext == ".glb") return load_file(LoadGltfInto, FramingCamera);
    throw SceneError({spec, 0, {}},
                     fmt::format("unsupported scene format '{}' (use .obj, .mgf, .gltf, .glb or "
                                 ".json)",
                                 ext));
}

}  // namespace wavelux
