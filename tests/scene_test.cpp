// Scene model and loaders: the built-in Cornell box, OBJ+MTL and JSON scenes, and every class
// of bad input (located error, nothing loaded).

#include <catch2/catch.hpp>

#include <cmath>

#include "scene/loader.h"
#include "scene/obj_writer.h"
#include "test_util.h"

using namespace wavelux;
using test::SceneErrorOf;
using test::TempDir;

namespace {

const char* kMtl =
    "newmtl white\nKd 0.7 0.7 0.7\n"
    "newmtl lamp\nKd 0 0 0\nKe 10 10 10\n"
    "newmtl shiny\nKd 0.4 0.4 0.4\nKs 0.3 0.3 0.3\nNs 40\n";
}  // namespace

TEST_CASE("built-in Cornell box has the classic layout", "[scene]") {
    const Scene s = BuiltinCornellBox();
    const SceneStats st = s.Stats();
    // 5 walls + light + 2 blocks of 5 faces; all quads (measured walls projected to planes).
    CHECK(st.surfaces == 16);
    CHECK(st.quads == 16);
    CHECK(st.emitters == 1);
    CHECK(st.bounds.hi.x == Approx(556).margin(1));
    CHECK(st.bounds.hi.y == Approx(548.8).margin(0.5));
    CHECK(st.bounds.hi.z == Approx(559.2).margin(0.5));
    // Walls face the room's centre; block faces face away from their block.
    for (const Surface& surf : s.surfaces) {
        INFO(surf.name);
        if (surf.name.find("block") != std::string::npos) continue;
        CHECK(Dot(surf.normal, Vec3{278, 274, 280} - surf.shape.Centroid()) > 0);
    }
    CHECK(s.has_camera);
    CHECK(s.camera.eye.z < 0);
}

TEST_CASE("OBJ + MTL: materials, names, polygons", "[scene]") {
    TempDir dir;
    dir.Write("room.mtl", kMtl);
    const std::string obj =
        dir.Write("room.obj",
                  "mtllib room.mtl\n"
                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"             // 1-4 unit square
                  "v 0 0 1\nv 2 0 1\nv 2 1 1\nv 1 1.5 1\nv 0 1 1\n"  // 5-9 pentagon
                  "v 0 0 2\nv 1 0 2\nv 1 1 2.5\nv 0 1 2\n"           // 10-13 non-planar quad
                  "v 5 5 5\nv 6 6 6\nv 7 7 7\n"                      // 14-16 collinear: zero area
                  "o panel\nusemtl white\nf 1 2 3 4\n"
                  "o lamp\nusemtl lamp\nf 5 6 7 8 9\n"
                  "g bent\nusemtl shiny\nf 10 11 12 13\n"
                  "g sliver\nf 14 15 16\n");
    const Scene s = LoadScene(obj);
    const SceneStats st = s.Stats();
    // quad + pentagon (3 triangles) + non-planar quad (2 triangles); the sliver is dropped.
    CHECK(st.quads == 1);
    CHECK(st.triangles == 5);
    CHECK(st.emitters == 3);
    CHECK(st.total_area ==
          Approx(1.0 + 2.5 + std::sqrt(1.25) /* bent: two triangles */).epsilon(0.02));
    REQUIRE(s.warnings.size() == 1);
    CHECK(s.warnings[0].find("sliver") != std::string::npos);
    CHECK(s.warnings[0].find("room.obj:28") != std::string::npos);
    const Material& lamp = s.materials[std::size_t(s.FindMaterial("lamp"))];
    CHECK(lamp.emission == Rgb(10.0f));
    const Material& shiny = s.materials[std::size_t(s.FindMaterial("shiny"))];
    REQUIRE(shiny.phong.has_value());
    CHECK(shiny.phong->exponent == 40.0f);
    CHECK(s.surfaces[0].name == "panel");
    CHECK(s.surfaces[0].normal.z == Approx(1.0));
}

TEST_CASE("OBJ + MTL: PBR metallic-roughness (Pm, Pr) becomes a GGX conductor", "[scene]") {
    // As glTF: diffuse Kd·(1 − Pm), reflectance Kd·Pm, α = Pr².
    TempDir dir;
    dir.Write("pbr.mtl", "newmtl gold\nKd 0.8 0.6 0.2\nPm 0.75\nPr 0.4\n");
    const std::string obj = dir.Write(
        "pbr.obj", "mtllib pbr.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl gold\nf 1 2 3 4\n");
    const Scene s = LoadScene(obj);
    const Material& m = s.materials[std::size_t(s.FindMaterial("gold"))];
    REQUIRE(m.ggx.has_value());
    CHECK(m.ggx->roughness == Approx(0.16f));
    CHECK(m.ggx->reflectance.r == Approx(0.6f));
    CHECK(m.ggx->reflectance.b == Approx(0.15f));
    CHECK(m.diffuse.g == Approx(0.15f));
    CHECK(m.IsGlossy());
    dir.Write("badpbr.mtl", "newmtl x\nKd 0.5 0.5 0.5\nPm 1.5\n");
    const std::string bad = dir.Write(
        "badpbr.obj", "mtllib badpbr.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
    CHECK_THAT(SceneErrorOf([&] { LoadScene(bad); }),
               Catch::Contains("badpbr.mtl:3") && Catch::Contains("Pm must be in [0, 1]"));
}

TEST_CASE("OBJ bad input gives located errors", "[scene][errors]") {
    TempDir dir;
    dir.Write("ok.mtl", kMtl);
    SECTION("NaN vertex") {
        const auto p = dir.Write("a.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("a.obj:2") && Catch::Contains("non-finite"));
    }
    SECTION("index out of range") {
        const auto p = dir.Write("b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("b.obj:4") && Catch::Contains("out of range"));
    }
    SECTION("missing MTL") {
        const auto p = dir.Write("c.obj", "mtllib nothere.mtl\nv 0 0 0\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("c.obj:1") && Catch::Contains("missing MTL"));
    }
    SECTION("undefined material") {
        const auto p = dir.Write("d.obj", "mtllib ok.mtl\nusemtl nosuch\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("d.obj:2"));
    }
    SECTION("reflectance out of range") {
        dir.Write("bad.mtl", "newmtl w\nKd 0.5 0.5 0.5\nnewmtl hot\nKd 1.2 0.5 0.5\n");
        const auto p =
            dir.Write("e.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hot\nf 1 2 3\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("bad.mtl:3") && Catch::Contains("[0, 1)"));
    }
    SECTION("negative emission") {
        dir.Write("neg.mtl", "newmtl l\nKe -1 0 0\n");
        const auto p =
            dir.Write("f.obj", "mtllib neg.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl l\nf 1 2 3\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("neg.mtl:1") && Catch::Contains("emission"));
    }
    SECTION("unreadable file") {
        CHECK_THAT(SceneErrorOf([&] { LoadScene(dir.File("nothing.obj")); }),
                   Catch::Contains("does not exist"));
    }
    SECTION("malformed number") {
        const auto p = dir.Write("g.obj", "v 0 0 zero\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("g.obj:1"));
    }
}

TEST_CASE("JSON scene: inline surfaces, includes, overrides, assign, camera", "[scene]") {
    TempDir dir;
    dir.Write("room.mtl", kMtl);
    dir.Write("room.obj",
              "mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\no tall_box\nusemtl white\nf 1 "
              "2 3 4\n");
    const auto p = dir.Write("scene.json", R"({
      "include": ["room.obj"],
      "materials": {
        "white": {"diffuse": [0.5, 0.5, 0.5]},
        "paper": {"diffuse": 0.8, "two_sided": true},
        "metal": {"ggx": {"reflectance": [0.7, 0.7, 0.7], "roughness": 0.2}},
        "furnace": {"diffuse": 0.3, "constant_albedo": {"reflectance": 0.5}}
      },
      "assign": {"tall_*": "metal"},
      "surfaces": [
        {"name": "sheet", "quad": [[0,0,1],[1,0,1],[1,1,1],[0,1,1]], "material": "paper"},
        {"name": "shard", "triangle": [[0,0,2],[1,0,2],[0,1,2]], "material": "white"}
      ],
      "camera": {"eye": [0.5, 0.5, 5], "target": [0.5, 0.5, 0], "up": [0, 1, 0],
                 "fov_deg": 40, "width": 64, "height": 48},
      "solver": {"eps": 0.01}
    })");
    const Scene s = LoadScene(p);
    const SceneStats st = s.Stats();
    CHECK(st.surfaces == 4);  // box face, sheet (front + back copy), shard
    CHECK(st.two_sided == 1);
    CHECK(s.materials[std::size_t(s.FindMaterial("white"))].diffuse == Rgb(0.5f));  // overridden
    CHECK(s.materials[s.surfaces[0].material].name == "metal");                     // assigned
    const Material& furnace = s.materials[std::size_t(s.FindMaterial("furnace"))];
    REQUIRE(furnace.constant_albedo);
    CHECK(furnace.constant_albedo->reflectance == Rgb(0.5f));
    CHECK(furnace.IsGlossy());
    CHECK(s.camera.width == 64);
    CHECK(s.camera.height == 48);
    REQUIRE(s.solver_settings.size() == 1);
    CHECK(s.solver_settings[0].key == "eps");
    CHECK(s.solver_settings[0].kind == SceneSetting::Kind::Number);
    // The back copy of the two-sided sheet faces the other way.
    const Surface& front = s.surfaces[1];
    REQUIRE(front.twin >= 0);
    CHECK(Dot(front.normal, s.surfaces[std::size_t(front.twin)].normal) == Approx(-1.0));
}

TEST_CASE("JSON bad input names the JSON path", "[scene][errors]") {
    TempDir dir;
    SECTION("unknown key") {
        const auto p = dir.Write("a.json", R"({"materials": {"w": {"difuse": 0.5}}})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("a.json") && Catch::Contains("/materials/w/difuse"));
    }
    SECTION("unknown top-level key") {
        const auto p = dir.Write("b.json", R"({"surface": []})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("/surface"));
    }
    SECTION("syntax error has a line") {
        const auto p =
            dir.Write("c.json", "{\n\"materials\": {\n\"w\": {\"diffuse\": 0.5,}\n}\n}\n");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("c.json:3"));
    }
    SECTION("unknown material") {
        const auto p = dir.Write(
            "d.json",
            R"({"surfaces": [{"triangle": [[0,0,0],[1,0,0],[0,1,0]], "material": "nope"}]})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("/surfaces/0/material"));
    }
    SECTION("non-finite vertex") {
        const auto p = dir.Write("e.json", R"({"materials": {"w": {"diffuse": 0.5}},
            "surfaces": [{"triangle": [[0,0,0],[1,0,0],[0,"x",0]], "material": "w"}]})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("/surfaces/0/triangle/2/1"));
    }
    SECTION("reflectance of one") {
        const auto p = dir.Write("f.json", R"({"materials": {"w": {"diffuse": 1.0}}})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("/materials/w"));
    }
    SECTION("diffuse + constant_albedo reflectance of one") {
        const auto p = dir.Write(
            "c.json",
            R"({"materials": {"w": {"diffuse": 0.5, "constant_albedo": {"reflectance": 0.5}}}})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }),
                   Catch::Contains("diffuse + constant_albedo reflectance"));
    }
    SECTION("two glossy lobes") {
        const auto p = dir.Write(
            "l.json",
            R"({"materials": {"w": {"phong": {"exponent": 5}, "ggx": {"roughness": 0.3}}}})");
        CHECK_THAT(SceneErrorOf([&] { LoadScene(p); }), Catch::Contains("at most one glossy lobe"));
    }
    SECTION("unknown builtin") {
        CHECK_THAT(SceneErrorOf([&] { LoadScene("builtin:nothing"); }),
                   Catch::Contains("builtin:cornell"));
    }
}

TEST_CASE("garbage geometry never crashes", "[scene][errors]") {
    // Huge, tiny, degenerate and non-finite polygons: a clean error or a clean result.
    Scene s;
    s.AddMaterial(test::MakeMaterial("w", 0.5f));
    CHECK_THROWS_AS(s.AddPolygon({{0, 0, 0}, {1, 0, 0}, {0, INFINITY, 0}}, 0, "inf", {}),
                    SceneError);
    CHECK_THROWS_AS(s.AddPolygon({{0, 0, 0}, {1, 0, 0}}, 0, "two", {}), SceneError);
    s.AddPolygon({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, 0, "point", {});
    s.AddPolygon({{0, 0, 0}, {1e30, 0, 0}, {0, 1e30, 0}}, 0, "huge", {});
    s.AddPolygon({{0, 0, 0}, {1e-20, 0, 0}, {0, 1e-20, 0}}, 0, "tiny", {});
    // A bow-tie quad is not convex: it is triangulated instead of kept as a quad.
    s.AddPolygon({{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}}, 0, "bowtie", {});
    s.Finalize();
    for (const Surface& surf : s.surfaces) CHECK(std::isfinite(surf.area));
    CHECK(s.warnings.size() >= 1);
}

TEST_CASE("fuzzer findings stay fixed: malformed OBJ vertex lines give a located error",
          "[scene][errors]") {
    // A file the OBJ fuzzer made: the parser's reading of its broken vertex lines indexed past
    // the vertex array (a heap overflow under ASan). It must give the loader's own error.
    const std::string path =
        std::string(WAVELUX_SOURCE_DIR) + "/tests/data/obj_vertex_index_overflow.obj";
    CHECK_THROWS_WITH(LoadScene(path), Catch::Contains("obj_vertex_index_overflow.obj:"));
    CHECK_THROWS_AS(LoadScene(path), SceneError);
}

TEST_CASE("OBJ export round-trips a scene", "[scene]") {
    // Writing the built-in box as OBJ + MTL and loading it back gives the same surfaces,
    // areas and materials (names, reflectance, emission).
    test::TempDir dir;
    const Scene original = BuiltinCornellBox();
    const std::string path = dir.File("cornell.obj");
    const ObjWriteStats st = WriteObj(original, path);
    CHECK(st.faces == original.surfaces.size());
    const Scene back = LoadScene(path);
    REQUIRE(back.surfaces.size() == original.surfaces.size());
    CHECK(back.TotalArea() == Approx(original.TotalArea()).epsilon(1e-6));
    for (std::size_t i = 0; i < back.surfaces.size(); ++i) {
        const Material& a = original.materials[original.surfaces[i].material];
        const Material& b = back.materials[back.surfaces[i].material];
        CHECK(a.name == b.name);
        CHECK(a.diffuse == b.diffuse);
        CHECK(a.emission == b.emission);
        CHECK(back.surfaces[i].name == original.surfaces[i].name);
    }
}

TEST_CASE("OBJ export keeps shading normals", "[scene]") {
    // A smooth MGF sphere (exact normals at every vertex) written as OBJ and loaded back: the
    // same front faces, all smooth, with the same normals across every face (to the writer's
    // nine significant digits). MGF materials are two-sided; the OBJ has the front faces only
    // (MTL cannot say two-sided).
    test::TempDir dir;
    const std::string mgf =
        dir.Write("ball.mgf", "m white =\n\tc\n\trd 0.5\nv c =\n\tp 0 0 0\nsph c 1\n");
    const Scene original = LoadScene(mgf);
    const std::string path = dir.File("ball.obj");
    const ObjWriteStats st = WriteObj(original, path);
    REQUIRE(st.smooth_faces > 0);
    CHECK(st.smooth_faces == st.faces);
    std::vector<std::uint32_t> fronts;
    for (std::uint32_t i = 0; i < original.surfaces.size(); ++i)
        if (!original.surfaces[i].back_side) fronts.push_back(i);
    const Scene back = LoadScene(path);
    REQUIRE(back.surfaces.size() == fronts.size());
    double worst = 0;
    for (std::uint32_t i = 0; i < back.surfaces.size(); ++i) {
        const std::uint32_t o = fronts[i];
        REQUIRE(back.surfaces[i].shading_normals >= 0);
        REQUIRE(back.surfaces[i].shape.count == original.surfaces[o].shape.count);
        for (const Vec2& uv : {Vec2{0, 0}, Vec2{0.5, 0.25}, Vec2{0.2, 0.7}})
            worst =
                std::max(worst, Length(back.ShadingNormal(i, uv) - original.ShadingNormal(o, uv)));
    }
    CHECK(worst < 1e-7);
}

TEST_CASE("shading normals: interpolation, orientation, back copies, flat faces", "[scene]") {
    Scene scene;
    Material two = test::MakeMaterial("two", 0.5f);
    two.two_sided = true;
    const auto m = scene.AddMaterial(two);
    const Vec3 n0 = Normalize(Vec3{0.2, 0, 1}), n1 = Normalize(Vec3{0, 0.3, 1}),
               n2 = Normalize(Vec3{-0.1, -0.2, 1});
    const std::vector<Vec3> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const Vec3 given[3] = {n0, n1, n2};
    scene.AddPolygon(tri, m, "smooth", {}, given);
    // The same normals given pointing away from the face are turned to its front.
    const Vec3 away[3] = {-n0, -n1, -n2};
    scene.AddPolygon(tri, m, "turned", {}, away);
    // Normals equal to the geometric one, or a zero one, store nothing: the face is flat.
    const Vec3 up[4] = {{0, 0, 2}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, m, "flat", {}, up);
    const Vec3 zero[3] = {n0, {0, 0, 0}, n2};
    scene.AddPolygon(tri, m, "zero", {}, zero);
    CHECK_THROWS_AS(scene.AddPolygon(tri, m, "nan", {}, std::vector<Vec3>{n0, n1, {NAN, 0, 1}}),
                    SceneError);
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 8);
    CHECK(scene.shading_normals.size() == 4);  // two faces and their back copies
    CHECK(scene.surfaces[2].shading_normals < 0);
    CHECK(scene.surfaces[3].shading_normals < 0);
    for (int s = 0; s < 2; ++s) {
        // Barycentric interpolation: the vertex normals at the corners (u, w) = (0,0), (1,0),
        // (0,1), their normalized mean at the centroid.
        auto near = [](const Vec3& a, const Vec3& b) { return Length(a - b) < 1e-12; };
        CHECK(near(scene.ShadingNormal(std::uint32_t(s), {0, 0}), n0));
        CHECK(near(scene.ShadingNormal(std::uint32_t(s), {1, 0}), n1));
        CHECK(near(scene.ShadingNormal(std::uint32_t(s), {0, 1}), n2));
        const Vec3 centre{1.0 / 3, 1.0 / 3, 0};
        CHECK(near(scene.ShadingNormalAt(std::uint32_t(s), centre), Normalize(n0 + n1 + n2)));
        // The back copy shades the same point with the opposite normal.
        const std::uint32_t back = std::uint32_t(scene.surfaces[std::size_t(s)].twin);
        CHECK(near(scene.ShadingNormalAt(back, centre), -Normalize(n0 + n1 + n2)));
        CHECK(near(scene.ShadingNormalAt(back, {0, 1, 0}), -n2));
    }
    // Flat surfaces shade with their geometric normal.
    CHECK(scene.ShadingNormalAt(2, {0.5, 0.5, 0}).z == 1.0);
}

TEST_CASE("OBJ vn normals become shading normals", "[scene]") {
    TempDir dir;
    const std::string path = dir.Write("smooth.obj",
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 1\nvn 0 1 1\nvn 0 0 1\n"
                                       "f 1//1 2//2 3//3\nf 1 2 3\n");
    const Scene scene = LoadScene(path);
    REQUIRE(scene.surfaces.size() == 2);
    CHECK(scene.surfaces[1].shading_normals < 0);   // no vn on its vertices
    const Vec3 n = scene.ShadingNormal(0, {1, 0});  // vertex 2
    CHECK(Length(n - Normalize(Vec3{0, 1, 1})) < 1e-6);
    // A normal past the range of a float is an error at the face that uses it.
    const std::string bad = dir.Write("badvn.obj",
                                      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1e999 0 1\n"
                                      "vn 0 0 1\nf 1//1 2//2 3//2\n");
    const std::string msg = test::SceneErrorOf([&] { LoadScene(bad); });
    INFO(msg);
    CHECK(msg.find("badvn.obj:6") != std::string::npos);
    CHECK(msg.find("non-finite normal") != std::string::npos);
}
