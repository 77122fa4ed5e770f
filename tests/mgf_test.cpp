// MGF loader: the example scenes, tessellation, transforms and arrays, includes, colour
// conversion and located errors.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>

#include <cmath>
#include <string>

#include "scene/loader.h"
#include "test_util.h"
#include "util/math.h"

using namespace wavelux;
using test::SceneErrorOf;
using test::TempDir;

namespace {

// RenderPark's example scenes, shipped with the tests (tests/data/mgf); a test that needs
// them fails when they are missing.
const std::string kMgfDir = std::string(WAVELUX_SOURCE_DIR) + "/tests/data/mgf/";
#define REQUIRE_SHARED_SCENES() REQUIRE(std::filesystem::exists(kMgfDir + "cube.mgf"))

Scene LoadMgf(const std::string& path, int segments = 24) {
    Scene s;
    s.source = path;
    MgfOptions o;
    o.sphere_segments = segments;
    LoadMgfInto(path, s, o);
    s.Finalize();
    return s;
}

// One-sided grey material plus a unit-ish vertex set used by several tests.
const char* kHeader =
    "m grey =\n sides 1\n c\n rd 0.5\n"
    "v o =\n p 0 0 0\n n 0 0 1\n"
    "v a =\n p 1 0 0\nv b =\n p 1 1 0\nv c =\n p 0 1 0\n";

}  // namespace

TEST_CASE("cube.mgf loads with exact counts", "[mgf]") {
    REQUIRE_SHARED_SCENES();
    const Scene s = LoadScene(kMgfDir + "cube.mgf");
    const SceneStats st = s.Stats();
    // 65 triangles and one quad, all with two-sided (default) materials: 66 × 2 surfaces.
    CHECK(st.surfaces == 132);
    CHECK(st.quads == 2);
    CHECK(st.triangles == 130);
    CHECK(st.two_sided == 66);
    // The light "bovenlicht" is two triangles (front and back copies).
    CHECK(st.emitters == 4);
    CHECK(s.FindMaterial("bovenlicht") >= 0);
    const Material& lamp = s.materials[std::size_t(s.FindMaterial("bovenlicht"))];
    // ed 200000 lm/m² → 200000 / (π · 179) W/(sr·m²) at luminance-normalized colour.
    CHECK(lamp.emission.Luminance() == Approx(200000 / (kPi * 179)).epsilon(0.02));
    CHECK(st.bounds.lo.x == Approx(0).margin(1e-9));
    CHECK(st.bounds.hi.x == Approx(10).margin(1e-9));
    CHECK(st.bounds.hi.z == Approx(10).margin(1e-9));
    CHECK_FALSE(s.has_camera);
    // MGF is z-up: the framing camera looks horizontally at the centre with +z up, from
    // outside the bounds, and sees every corner of the box.
    const Camera& cam = s.camera;
    const Vec3 centre = st.bounds.Center();
    CHECK(cam.up.z == 1);
    CHECK(cam.target.x == Approx(centre.x));
    CHECK(cam.target.y == Approx(centre.y));
    CHECK(cam.target.z == Approx(centre.z));
    CHECK(cam.eye.z == Approx(cam.target.z));  // horizontal
    CHECK(cam.eye.y < st.bounds.lo.y);         // outside
    const Vec3 forward = Normalize(cam.target - cam.eye);
    const double half = 0.5 * cam.fov_deg * kPi / 180;
    for (int k = 0; k < 8; ++k) {
        const Vec3 corner{k & 1 ? st.bounds.hi.x : st.bounds.lo.x,
                          k & 2 ? st.bounds.hi.y : st.bounds.lo.y,
                          k & 4 ? st.bounds.hi.z : st.bounds.lo.z};
        const Vec3 to = corner - cam.eye;
        const double depth = Dot(to, forward);
        REQUIRE(depth > 0);
        CHECK(std::abs(to.z) / depth <= std::tan(half));                    // vertically
        CHECK(std::abs(Dot(to, Vec3{1, 0, 0})) / depth <= std::tan(half));  // square image
    }
}

TEST_CASE("floor_gloss.mgf: transformed block, glossy floor, clamped colour", "[mgf]") {
    REQUIRE_SHARED_SCENES();
    const Scene s = LoadScene(kMgfDir + "floor_gloss.mgf");
    const SceneStats st = s.Stats();
    // 8 quads (the floor, a 6-face stand under xf, the light) and one sphere of 24 × 12
    // segments (48 pole triangles, 240 quads); all two-sided.
    CHECK(st.surfaces == 2 * (8 + 288));
    CHECK(st.quads == 2 * (8 + 240));
    CHECK(st.triangles == 2 * 48);
    CHECK(st.emitters == 2);
    CHECK(st.bounds.hi.x == Approx(10));
    CHECK(st.bounds.hi.z == Approx(3));
    bool glossy = false;
    for (const Material& m : s.materials) glossy = glossy || bool(m.ward);
    CHECK(glossy);
}

TEST_CASE("every example MGF scene loads with sane counts", "[mgf]") {
    REQUIRE_SHARED_SCENES();
    struct Case {
        const char* file;
        std::size_t min_surfaces;
        bool lights;
    };
    const Case cases[] = {
        {"cube.mgf", 100, true},
        {"corridor.mgf", 20, true},
        {"examp1.mgf", 20, true},
        {"floor_gloss.mgf", 8, true},
        {"soda.mgf", 1000, true},
        {"office1/graz.mgf", 100, true},
        {"office2/office2.mgf", 100, true},
        {"office3/office.mgf", 100, true},
        {"salon/classroom.mgf", 100, true},
        {"hospital/hosp.mgf", 1000, true},
        {"hospital/main.mgf", 1000, true},
    };
    for (const Case& c : cases) {
        INFO(c.file);
        const Scene s = LoadScene(kMgfDir + c.file);
        const SceneStats st = s.Stats();
        CHECK(st.surfaces >= c.min_surfaces);
        CHECK(st.materials > 0);
        if (c.lights) CHECK(st.emitters > 0);
        CHECK_FALSE(st.bounds.Empty());
        const Vec3 d = st.bounds.Diagonal();
        // Rooms and objects in metres: somewhere between a few centimetres and a kilometre.
        CHECK(Length(d) > 0.05);
        CHECK(Length(d) < 1000);
        CHECK(IsFinite(st.bounds.lo));
    }
    // Material libraries hold no geometry but must parse.
    for (const char* lib :
         {"Materials/custommats.mgf", "Materials/dupont.mgf", "Materials/illums.mgf",
          "Materials/macbeth.mgf", "Materials/munsell.mgf", "Materials/objects.mgf",
          "Materials/realobj.mgf", "Materials/test.mgf"}) {
        INFO(lib);
        Scene s;
        CHECK_NOTHROW(LoadMgfInto(kMgfDir + lib, s));
    }
}

TEST_CASE("sphere area approaches 4πr² with resolution", "[mgf]") {
    TempDir dir;
    const std::string f = dir.Write("s.mgf", std::string(kHeader) + "sph o 2\n");
    double prev_err = 1e9;
    for (int n : {8, 16, 32, 64}) {
        const Scene s = LoadMgf(f, n);
        const double err = std::abs(s.TotalArea() - 4 * kPi * 4) / (4 * kPi * 4);
        CHECK(err < prev_err);
        prev_err = err;
    }
    CHECK(prev_err < 0.005);
    // Outward orientation; a negative radius turns it inward.
    for (const Surface& sf : LoadMgf(f, 16).surfaces)
        CHECK(Dot(sf.normal, sf.shape.Centroid()) > 0);
    const std::string g = dir.Write("g.mgf", std::string(kHeader) + "sph o -2\n");
    for (const Surface& sf : LoadMgf(g, 16).surfaces)
        CHECK(Dot(sf.normal, sf.shape.Centroid()) < 0);
}

TEST_CASE("primitives are tessellated with outward normals and the right size", "[mgf]") {
    TempDir dir;
    const int n = 64;
    SECTION("cylinder") {
        const Scene s = LoadMgf(
            dir.Write("c.mgf", std::string(kHeader) + "v top =\n p 0 0 3\ncyl o 1 top\n"), n);
        CHECK(s.TotalArea() == Approx(2 * kPi * 3).epsilon(0.01));
        for (const Surface& sf : s.surfaces) {
            const Vec3 c = sf.shape.Centroid();
            CHECK(Dot(sf.normal, Vec3{c.x, c.y, 0}) > 0);
        }
    }
    SECTION("cone to a point") {
        const Scene s = LoadMgf(
            dir.Write("k.mgf", std::string(kHeader) + "v top =\n p 0 0 1\ncone o 1 top 0\n"), n);
        CHECK(s.TotalArea() == Approx(kPi * std::sqrt(2.0)).epsilon(0.01));
        for (const Surface& sf : s.surfaces) CHECK(sf.normal.z > 0);
    }
    SECTION("ring faces along the vertex normal") {
        const Scene s = LoadMgf(dir.Write("r.mgf", std::string(kHeader) + "ring o 1 2\n"), n);
        CHECK(s.TotalArea() == Approx(kPi * 3).epsilon(0.01));
        for (const Surface& sf : s.surfaces) CHECK(sf.normal.z == Approx(1));
    }
    SECTION("torus") {
        const Scene s = LoadMgf(dir.Write("t.mgf", std::string(kHeader) + "torus o 1 3\n"), n);
        // Major radius 2, tube radius 1: area 4π² R r.
        CHECK(s.TotalArea() == Approx(4 * kPi * kPi * 2).epsilon(0.01));
        for (const Surface& sf : s.surfaces) {
            const Vec3 c = sf.shape.Centroid();
            const Vec3 axis_pt = Normalize(Vec3{c.x, c.y, 0}) * 2.0;
            CHECK(Dot(sf.normal, c - axis_pt) > 0);
        }
    }
    SECTION("prism is a closed solid with outward faces") {
        // Base a unit square facing +z, extruded 2 downward (against its normal).
        const Scene s = LoadMgf(dir.Write("p.mgf", std::string(kHeader) + "prism o a b c 2\n"), n);
        CHECK(s.Stats().surfaces == 6);
        CHECK(s.TotalArea() == Approx(2 * 1 + 4 * 2));
        const Vec3 centre{0.5, 0.5, -1};
        for (const Surface& sf : s.surfaces)
            CHECK(Dot(sf.normal, sf.shape.Centroid() - centre) > 0);
    }
}

TEST_CASE("faces with holes (seams) and large faces triangulate to the right area", "[mgf]") {
    TempDir dir;
    // 4×4 square with a 2×2 hole joined by a seam: area 16 − 4.
    const std::string f =
        dir.Write("h.mgf",
                  "m w =\n sides 1\n rd .5\n"
                  "v v1 =\n p 0 0 0\nv v2 =\n p 4 0 0\nv v3 =\n p 4 4 0\nv v4 =\n p 0 4 0\n"
                  "v v5 =\n p 1 3 0\nv v6 =\n p 3 3 0\nv v7 =\n p 3 1 0\nv v8 =\n p 1 1 0\n"
                  "f v1 v2 v3 v4 v5 v6 v7 v8 v5 v4\n");
    const Scene s = LoadMgf(f);
    CHECK(s.TotalArea() == Approx(12));
    for (const Surface& sf : s.surfaces) CHECK(sf.normal.z == Approx(1));
    // A 75-gon approximating a circle.
    std::string text = "m w =\n sides 1\n rd .5\n";
    std::string face = "f";
    for (int i = 0; i < 75; ++i) {
        const double a = 2 * kPi * i / 75;
        text += "v p" + std::to_string(i) + " =\n p " + std::to_string(std::cos(a)) + " " +
                std::to_string(std::sin(a)) + " 0\n";
        face += " p" + std::to_string(i);
    }
    const Scene c = LoadMgf(dir.Write("c.mgf", text + face + "\n"));
    CHECK(c.TotalArea() == Approx(0.5 * 75 * std::sin(2 * kPi / 75)).epsilon(1e-4));
}

TEST_CASE("xf compositions and arrays place copies where expected", "[mgf]") {
    TempDir dir;
    SECTION("arguments apply in order; nested contexts are prepended") {
        // Point (1,0,0) → rz 90 → (0,1,0) → t (5,0,0) → (5,1,0); the enclosing -s 2 is then
        // applied last: (10,2,0). Vertices are not transformed where they are defined.
        const Scene s = LoadMgf(dir.Write(
            "x.mgf",
            std::string(kHeader) + "xf -s 2\nxf -rz 90 -t 5 0 0\nsph a 0.1\nxf\nxf\nsph a 0.1\n"));
        Bounds3 first, second;
        for (const Surface& sf : s.surfaces) {
            const Vec3 c = sf.shape.Centroid();
            (c.x > 5 ? first : second).Extend(sf.shape.Bounds());
        }
        CHECK(first.Center().x == Approx(10).margin(1e-6));
        CHECK(first.Center().y == Approx(2).margin(1e-6));
        CHECK(first.Diagonal().x == Approx(0.4).margin(1e-6));  // radius scaled to 0.2
        CHECK(second.Center().x == Approx(1).margin(1e-6));
    }
    SECTION("multi-dimensional array with -i 1 final translation") {
        const Scene s = LoadMgf(
            dir.Write("a.mgf", std::string(kHeader) +
                                   "xf -a 3 -t 1 0 0 -a 4 -t 0 1 0 -a 5 -t 0 0 1 -i 1 -t 15 30 45\n"
                                   "ring o 0 0.1\nxf\n"),
            8);
        CHECK(s.Stats().surfaces == 60 * 8);
        const Bounds3 b = s.Bounds();
        CHECK(b.lo.x == Approx(15 - 0.1).margin(1e-9));
        CHECK(b.hi.x == Approx(17 + 0.1).margin(1e-9));
        CHECK(b.hi.y == Approx(33 + 0.1).margin(1e-9));
        CHECK(b.lo.z == Approx(45));
        CHECK(b.hi.z == Approx(49));
    }
    SECTION("mirroring keeps outward orientation") {
        const Scene s = LoadMgf(dir.Write(
            "m.mgf", std::string(kHeader) + "v ctr =\n p 3 0 0\nxf -mx\nsph ctr 1\nxf\n"));
        for (const Surface& sf : s.surfaces) {
            CHECK(sf.shape.Centroid().x < 0);
            CHECK(Dot(sf.normal, sf.shape.Centroid() - Vec3{-3, 0, 0}) > 0);
        }
    }
    SECTION("object names nest with '.'") {
        const Scene s = LoadMgf(
            dir.Write("o.mgf", std::string(kHeader) + "o body\no arm\nf o a b\no\no\nf o b c\n"));
        REQUIRE(s.surfaces.size() == 2);
        CHECK(s.surfaces[0].name == "body.arm");
        CHECK(s.surfaces[1].name == "o");  // outside any object: the file stem
        CHECK(s.surfaces[0].origin.line == 16);
    }
}

TEST_CASE("i with a transform nests inside enclosing xf", "[mgf]") {
    TempDir dir;
    std::filesystem::create_directories(dir.path() / "sub");
    dir.Write("sub/part.mgf", "v q =\n p 1 0 0\nxf -t 0 0 1\nsph q 0.1\nxf\n");
    const std::string top =
        dir.Write("top.mgf", std::string(kHeader) +
                                 "xf -t 100 0 0\ni sub/part.mgf -rz 90 -a 2 -t 0 10 0\nxf\n");
    const Scene s = LoadMgf(top);
    // (1,0,0) → +z 1 (inside the file) → rz 90 → (0,1,1) → array step (0,10,0) → +x 100.
    Bounds3 lo, hi;
    for (const Surface& sf : s.surfaces)
        (sf.shape.Centroid().y < 5 ? lo : hi).Extend(sf.shape.Bounds());
    CHECK(lo.Center().x == Approx(100).margin(1e-6));
    CHECK(lo.Center().y == Approx(1).margin(1e-6));
    CHECK(lo.Center().z == Approx(1).margin(1e-6));
    CHECK(hi.Center().y == Approx(11).margin(1e-6));
    // Surfaces keep the included file as their origin.
    CHECK(s.surfaces[0].origin.file.str().find("part.mgf") != std::string::npos);
    CHECK(s.surfaces[0].origin.line == 4);
}

TEST_CASE("MGF colours: equal-energy white is neutral, luminance normalization", "[mgf]") {
    TempDir dir;
    const Scene s = LoadMgf(dir.Write(
        "c.mgf",
        "m n =\n sides 1\n c\n cxy 0.333333333 0.333333333\n rd 0.5\n"
        "m d =\n sides 1\n c\n rd 0.25\n"
        "m r =\n sides 1\n c\n cxy 0.5 0.35\n rd 0.3\n"
        "m b =\n sides 1\n c\n cct 2800\n rd 0.3\n"
        "m s =\n sides 1\n c\n cspec 380 780 1 1 1 1 1\n rd 0.4\n"
        "c R =\n cxy .64 .33\nc G =\n cxy .3 .6\nc B =\n cxy .15 .06\n"
        "m x =\n sides 1\n c\n cmix 1 R 1 G 1 B\n rd 0.3\n"
        "m lamp =\n c\n ed 1000\n"
        "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\n"
        "m n\nf a b c\nm d\nf a b c\nm r\nf a b c\nm b\nf a b c\nm s\nf a b c\nm x\nf a b c\n"
        "m lamp\nf a b c\n"));
    auto mat = [&](const char* n) {
        REQUIRE(s.FindMaterial(n) >= 0);
        return s.materials[std::size_t(s.FindMaterial(n))];
    };
    const Rgb n = mat("n").diffuse;
    CHECK(n.r == Approx(0.5).epsilon(1e-5));
    CHECK(n.g == Approx(0.5).epsilon(1e-5));
    CHECK(n.b == Approx(0.5).epsilon(1e-5));
    CHECK(mat("d").diffuse.r == Approx(0.25).epsilon(1e-6));  // default colour: neutral
    const Rgb r = mat("r").diffuse;
    CHECK(r.r > r.g);
    CHECK(r.g > r.b);
    const Rgb b = mat("b").diffuse;  // 2800 K: warm
    CHECK(b.r > b.b);
    // A flat spectrum is (close to) neutral with the fitted colour matching functions.
    const Rgb sp = mat("s").diffuse;
    CHECK(sp.r == Approx(0.4).epsilon(0.03));
    CHECK(sp.b == Approx(0.4).epsilon(0.03));
    CHECK(mat("x").diffuse.Max() > 0);
    // Lamp: 1000 lm/m² → 1000/(π·179) W/(sr·m²), neutral; default material is two-sided.
    const Material lamp = mat("lamp");
    CHECK(lamp.emission.g == Approx(1000 / (kPi * 179)).epsilon(1e-5));
    CHECK(lamp.two_sided);
    CHECK_FALSE(mat("n").two_sided);
}

TEST_CASE("MGF materials: rs → Ward, clamping, copies, transmission warning", "[mgf]") {
    TempDir dir;
    const Scene s =
        LoadMgf(dir.Write("m.mgf",
                          "m gloss =\n rd .3\n rs .1 .05\n"
                          "m hot =\n rd .8\n rs .4 .1\n"
                          "m copy = gloss\n rd .2\n"
                          "m glass =\n ts .8 0\n rs .06 0\n"
                          "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\n"
                          "m gloss\nf a b c\nm hot\nf a b c\nm copy\nf a b c\nm glass\nf a b c\n"
                          "bogus 1 2 3\nmore junk\nies lamp.ies -t 0 0 1\n"));
    auto mat = [&](const char* n) { return s.materials[std::size_t(s.FindMaterial(n))]; };
    REQUIRE(mat("gloss").ward);
    CHECK(mat("gloss").ward->specular.g == Approx(0.1).epsilon(1e-5));
    CHECK(mat("gloss").ward->alpha_x == Approx(0.05));
    const Material hot = mat("hot");
    CHECK(hot.diffuse.g + hot.ward->specular.g < 1.0f);
    CHECK(mat("copy").diffuse.g == Approx(0.2).epsilon(1e-5));
    REQUIRE(mat("copy").ward);  // copied from the template
    std::string all;
    for (const auto& w : s.warnings) all += w + "\n";
    CHECK(all.find("transmission") != std::string::npos);
    CHECK(all.find("clamped") != std::string::npos);
    CHECK(all.find("skipped 2 line(s)") != std::string::npos);
    CHECK(all.find("m.mgf:28: 'ies' luminaires are unsupported") != std::string::npos);
}

TEST_CASE("MGF: redefined materials and vertices do not alter earlier geometry", "[mgf]") {
    TempDir dir;
    const Scene s = LoadMgf(dir.Write("r.mgf",
                                      "m w =\n sides 1\n rd .5\n"
                                      "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\n"
                                      "f a b c\nrd .1\nv b =\n p 2 0 0\nv d = b\nf a d c\n"));
    REQUIRE(s.surfaces.size() == 2);
    CHECK(s.materials[s.surfaces[0].material].diffuse.g == Approx(0.5).epsilon(1e-5));
    CHECK(s.materials[s.surfaces[1].material].diffuse.g == Approx(0.1).epsilon(1e-5));
    CHECK(s.surfaces[0].area == Approx(0.5));
    CHECK(s.surfaces[1].area == Approx(1.0));
}

TEST_CASE("stray lines in a file included twice give one summary warning", "[mgf]") {
    TempDir dir;
    dir.Write("part.mgf", "v q =\n 0 0 0\nsph q 1\n");
    const Scene s = LoadMgf(
        dir.Write("top.mgf", std::string(kHeader) + "i part.mgf -t 5 0 0\ni part.mgf -t 0 5 0\n"));
    int count = 0;
    for (const auto& w : s.warnings) count += w.find("unknown MGF entities") != std::string::npos;
    CHECK(count == 1);
    CHECK(s.Bounds().hi.x == Approx(6).margin(1e-9));
}

TEST_CASE("JSON scenes can include MGF files", "[mgf]") {
    TempDir dir;
    dir.Write("room.mgf", std::string(kHeader) + "m lamp =\n c\n ed 500\nf o a b c\n");
    const std::string j = dir.Write("s.json", R"({"include": ["room.mgf"]})");
    const Scene s = LoadScene(j);
    CHECK(s.Stats().emitters == 2);
}

TEST_CASE("MGF lexing: CRLF, continuations, number forms, long lines, no final newline", "[mgf]") {
    TempDir dir;
    std::string text =
        "m grey =\r\n sides 1\r\n c\r\n rd 0.5\r\n"
        "v o =\r\n\tp 0 0 0\r\n"
        "v a =\n p +2 0 0\n"              // leading '+'
        "v b =\n p 0x1p1 2e0 .0\n"        // a hexadecimal float (strtod fallback)
        "v c =\n p 0 \\\n 2 \\\r\n 0\n";  // continued over three lines
    // A comment longer than the loader's read block, then a face on the last line without a
    // newline.
    text += "# " + std::string(3 << 20, 'x') + "\n";
    text += "\t f o a b c";
    const Scene s = LoadMgf(dir.Write("lex.mgf", text));
    REQUIRE(s.surfaces.size() == 1);
    const Surface& f = s.surfaces[0];
    CHECK(f.shape.IsQuad());
    CHECK(f.area == Approx(4.0));
    CHECK(f.origin.line == 16);
    CHECK(f.name == "lex");
    CHECK(s.warnings.empty());
}

TEST_CASE("malformed MGF files give located errors", "[mgf]") {
    TempDir dir;
    auto check = [&](const std::string& name, const std::string& text, const std::string& where,
                     const std::string& what) {
        const std::string f = dir.Write(name, text);
        const std::string msg = SceneErrorOf([&] { LoadMgf(f); });
        INFO(msg);
        CHECK(msg.find(where) != std::string::npos);
        CHECK(msg.find(what) != std::string::npos);
    };
    check("args.mgf", "v a =\n p 1 2\n", "args.mgf:2", "argument");
    check("sph.mgf", "v a =\n p 1 2 3\nsph a\n", "sph.mgf:3", "argument");
    check("undefv.mgf", "v a =\n p 0 0 0\nf a b a\n", "undefv.mgf:3", "undefined vertex 'b'");
    check("undefm.mgf", "\n\nm nothing\n", "undefm.mgf:3", "undefined material 'nothing'");
    check("undefc.mgf", "c nothing\n", "undefc.mgf:1", "undefined colour");
    check("xf.mgf", "xf -t 1 2\n", "xf.mgf:1", "-t");
    check("num.mgf", "v a =\n p 1 x 3\n", "num.mgf:2", "malformed number");
    check("huge.mgf", "v a =\n p 1e999 0 0\n", "huge.mgf:2", "non-finite number");
    check("nan.mgf", "v a =\n p nan 0 0\n", "nan.mgf:2", "non-finite number");
    check("plus.mgf", "v a =\n p +-1 0 0\n", "plus.mgf:2", "malformed number");
    // Include errors: the missing file is reported at the include line of the includer.
    dir.Write("inner.mgf", "v a =\n p 0 0 0\n\nf a a\n");
    check("outer.mgf", "# top\ni inner.mgf\n", "inner.mgf:4", "argument");
    check("missing.mgf", "\ni nowhere.mgf\n", "missing.mgf:2", "nowhere.mgf");
    dir.Write("cyc_b.mgf", "\n\ni cyc_a.mgf\n");
    check("cyc_a.mgf", "i cyc_b.mgf\n", "cyc_b.mgf:3", "include cycle");
    check("self.mgf", "i self.mgf\n", "self.mgf:1", "include cycle");
    // Continued lines report the line where the entity starts.
    check("cont.mgf", "v a =\n p 0 \\\n 0 0 0\n", "cont.mgf:2", "argument");
}

TEST_CASE("the scene's surface cap stops an expanding file at the face that passes it", "[mgf]") {
    // 1,000 copies of one quad: within a cap of 1,000, one too many under a cap of 999; the
    // error names the face's line and the cap.
    TempDir dir;
    const std::string f = dir.Write("grid.mgf",
                                    "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 1 1 0\nv d =\n"
                                    " p 0 1 0\nxf -a 1000 -t 2 0 0\nf a b c d\nxf\n");
    const Scene fits = LoadScene(f, SceneLimits{1000});
    CHECK(fits.surfaces.size() == 2000);  // fronts and back copies
    const std::string msg = SceneErrorOf([&] { LoadScene(f, SceneLimits{999}); });
    INFO(msg);
    CHECK(msg.find("grid.mgf:10") != std::string::npos);
    CHECK(msg.find("more than 999 surfaces") != std::string::npos);
}

TEST_CASE("MGF shading normals: exact ones on curved primitives, n on face vertices", "[mgf]") {
    TempDir dir;
    // A sphere of radius 2 about (1, 2, 3), mirrored and scaled by 0.5 by its xf; an outward
    // cone; a face whose vertices carry n (one of them pointing away: turned with the others).
    const std::string f = dir.Write("smooth.mgf",
                                    "v c =\n p 1 2 3\nv a =\n p 0 0 0\nv b =\n p 0 0 1\n"
                                    "xf -s 0.5 -mx\nsph c 2\nxf\ncone a 1 b 0.5\n"
                                    "v p =\n p 5 0 0\n n 0.2 0 1\nv q =\n p 6 0 0\n n 0 0 1\n"
                                    "v r =\n p 5 1 0\n n 0 0.2 1\nf p q r\n");
    const Scene scene = LoadScene(f);
    const Vec3 centre{-0.5, 1, 1.5};  // (1, 2, 3) mirrored in x and halved
    std::size_t sphere = 0, cone = 0, face = 0;
    for (std::uint32_t s = 0; s < scene.surfaces.size(); ++s) {
        const Surface& surf = scene.surfaces[s];
        if (surf.back_side) continue;
        REQUIRE(surf.shading_normals >= 0);
        const Polygon& shape = surf.shape;
        for (int k = 0; k < shape.count; ++k) {
            const Vec3 p = shape.v[k];
            const Vec2 uv = shape.ParameterOf(p);
            const Vec3 n = scene.ShadingNormal(s, uv);
            if (std::abs(Length(p - centre) - 1) < 1e-9) {
                // Sphere: the radial direction (outward: the mirror is undone by the winding).
                CHECK(Length(n - (p - centre)) < 1e-9);
                ++sphere;
            } else if (p.x < 4) {
                // Cone from radius 1 at z = 0 to 0.5 at z = 1: perpendicular to the slant line
                // (1, 0, −0.5)/|·| in the radial plane, tilted up by atan(0.5).
                const Vec3 radial = Normalize(Vec3{p.x, p.y, 0});
                CHECK(Length(n - Normalize(radial + Vec3{0, 0, 0.5})) < 1e-9);
                ++cone;
            } else {
                const Vec3 expect = p.x > 5.5   ? Vec3{0, 0, 1}
                                    : p.y > 0.5 ? Normalize(Vec3{0, 0.2, 1})
                                                : Normalize(Vec3{0.2, 0, 1});
                CHECK(Length(n - expect) < 1e-9);
                ++face;
            }
        }
    }
    CHECK(sphere > 100);
    CHECK(cone == 24 * 4);
    CHECK(face == 3);
}
