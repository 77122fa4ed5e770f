// glTF base-colour textures (lib/scene/gltf_textures.h): the exact per-triangle average under
// nearest and bilinear reconstruction and every wrap mode, textures from GLB buffer views,
// external PNGs and embedded JPEGs, fall-backs with a warning, the bound on per-colour
// materials, stratified sampling of huge footprints.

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

double SrgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double LinearToSrgb(double l) {
    return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

Vec3 Times(const Vec3& a, const Vec3& b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}

// A small texture: 8-bit sRGB codes, rows top to bottom.
struct TestTexture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
    double Linear(int i, int j, int k) const {
        return SrgbToLinear(rgb[std::size_t((j * width + i) * 3 + k)] / 255.0);
    }
};

std::string PngBytes(const TempDir& dir, const TestTexture& t) {
    const std::string path = dir.File("texture.png");
    WritePng8(path, t.width, t.height, t.rgb);
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

int WrapIndex(int i, int n, int mode) {
    if (mode == 33071) return std::clamp(i, 0, n - 1);  // CLAMP_TO_EDGE
    if (mode == 33648) {                                // MIRRORED_REPEAT
        const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    return ((i % n) + n) % n;  // REPEAT
}

// The sampler's reconstruction (bilinear between texel centres or nearest) at (u, v), linear.
Vec3 Reconstruct(const TestTexture& t, double u, double v, int wrap, bool nearest) {
    const double x = u * t.width, y = v * t.height;
    auto texel = [&](int i, int j) {
        i = WrapIndex(i, t.width, wrap), j = WrapIndex(j, t.height, wrap);
        return Vec3{t.Linear(i, j, 0), t.Linear(i, j, 1), t.Linear(i, j, 2)};
    };
    if (nearest) return texel(int(std::floor(x)), int(std::floor(y)));
    const double fx = std::floor(x - 0.5), fy = std::floor(y - 0.5);
    const double s = x - 0.5 - fx, r = y - 0.5 - fy;
    const int i = int(fx), j = int(fy);
    return texel(i, j) * ((1 - s) * (1 - r)) + texel(i + 1, j) * (s * (1 - r)) +
           texel(i, j + 1) * ((1 - s) * r) + texel(i + 1, j + 1) * (s * r);
}

// Reference average over a UV triangle by the midpoint rule on 400² congruent sub-triangles
// (an independent method: the loader clips against the texel grid instead). The integrand is
// piecewise bilinear, so the rule's error is O(1/400²).
Vec3 ReferenceAverage(const TestTexture& t, const std::array<Vec2, 3>& uv, int wrap, bool nearest) {
    const int n = 400;
    Vec3 sum{};
    const Vec2 e1{(uv[1].x - uv[0].x) / n, (uv[1].y - uv[0].y) / n};
    const Vec2 e2{(uv[2].x - uv[0].x) / n, (uv[2].y - uv[0].y) / n};
    for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j)
            for (int up = 0; up < (i + j < n - 1 ? 2 : 1); ++up) {
                const double a = up ? i + 2.0 / 3 : i + 1.0 / 3, b = up ? j + 2.0 / 3 : j + 1.0 / 3;
                sum += Reconstruct(t, uv[0].x + a * e1.x + b * e2.x, uv[0].y + a * e1.y + b * e2.y,
                                   wrap, nearest);
            }
    return sum / (double(n) * n);
}

// A one-mesh document: `uvs.size()` triangles side by side, each with its own UV triangle,
// the texture as image 0 (`image` is the JSON of the image, e.g. a data URI), sampler
// settings and a factor. Positions (VEC3 float) then UVs (VEC2 float) in buffer 0.
struct TexturedDoc {
    std::vector<std::array<Vec2, 3>> uvs;
    json image;
    int wrap = 10497;
    int mag_filter = 9729;
    std::array<double, 3> factor{1, 1, 1};
    bool with_texcoords = true;
    int tex_coord = 0;

    std::string Payload() const {
        std::string b;
        for (std::size_t t = 0; t < uvs.size(); ++t) {
            const float x = float(2 * t);
            const float p[9] = {x, 0, 0, x + 1, 0, 0, x, 1, 0};
            for (float f : p) Append(b, f);
        }
        for (const auto& tri : uvs)
            for (const Vec2& v : tri) Append(b, float(v.x)), Append(b, float(v.y));
        return b;
    }
    json Document(const std::string& buffer_uri, std::size_t extra_bytes = 0) const {
        const std::size_t n = uvs.size(), pos_bytes = 36 * n, uv_bytes = 24 * n;
        json buffer = {{"byteLength", pos_bytes + uv_bytes + extra_bytes}};
        if (!buffer_uri.empty()) buffer["uri"] = buffer_uri;
        json attributes = {{"POSITION", 0}};
        if (with_texcoords) attributes[fmt::format("TEXCOORD_{}", tex_coord)] = 1;
        json views =
            json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos_bytes}},
                         {{"buffer", 0}, {"byteOffset", pos_bytes}, {"byteLength", uv_bytes}}});
        if (extra_bytes)
            views.push_back(
                {{"buffer", 0}, {"byteOffset", pos_bytes + uv_bytes}, {"byteLength", extra_bytes}});
        return json{
            {"asset", {{"version", "2.0"}}},
            {"scenes", json::array({{{"nodes", {0}}}})},
            {"nodes", json::array({{{"mesh", 0}}})},
            {"meshes",
             json::array(
                 {{{"name", "tex"},
                   {"primitives", json::array({{{"attributes", attributes}, {"material", 0}}})}}})},
            {"materials",
             json::array({{{"name", "painted"},
                           {"pbrMetallicRoughness",
                            {{"baseColorFactor", {factor[0], factor[1], factor[2], 1}},
                             {"baseColorTexture", {{"index", 0}, {"texCoord", tex_coord}}},
                             {"metallicFactor", 0}}}}})},
            {"textures", json::array({{{"source", 0}, {"sampler", 0}}})},
            {"samplers", json::array({{{"magFilter", mag_filter},
                                       {"minFilter", 9987},
                                       {"wrapS", wrap},
                                       {"wrapT", wrap}}})},
            {"images", json::array({image})},
            {"buffers", json::array({buffer})},
            {"bufferViews", views},
            {"accessors", json::array({{{"bufferView", 0},
                                        {"componentType", 5126},
                                        {"count", 3 * n},
                                        {"type", "VEC3"},
                                        {"min", {0, 0, 0}},
                                        {"max", {2 * n, 1, 0}}},
                                       {{"bufferView", 1},
                                        {"componentType", 5126},
                                        {"count", 3 * n},
                                        {"type", "VEC2"}}})},
        };
    }
    std::string Gltf() const {
        return Document("data:application/octet-stream;base64," + Base64(Payload())).dump();
    }
};

std::string PngDataUri(const std::string& png) {
    return "data:image/png;base64," + Base64(png);
}

// Columns of distinct colours, constant down each column (sRGB codes).
TestTexture Stripes() {
    const std::uint8_t cols[4][3] = {{200, 30, 90}, {10, 250, 128}, {60, 120, 180}, {240, 200, 20}};
    TestTexture t{4, 4, {}};
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            for (int k = 0; k < 3; ++k) t.rgb.push_back(cols[i][k]);
    return t;
}

// Sixteen different texels.
TestTexture Mosaic() {
    TestTexture t{4, 4, {}};
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
            t.rgb.push_back(std::uint8_t(20 + 60 * i));
            t.rgb.push_back(std::uint8_t(230 - 50 * j));
            t.rgb.push_back(std::uint8_t((37 * (i + 4 * j)) % 250));
        }
    return t;
}

// The material of surface `index` (front faces in file order) must be the quantized
// `expected` linear colour: within half a quantization step (1023 levels on the sRGB curve)
// plus the reference's own error.
void CheckColour(const Scene& s, std::size_t index, const Vec3& expected) {
    const Material& m = s.materials[s.surfaces[index].material];
    INFO("surface " << index << " material " << m.name << " expected " << expected);
    CHECK(m.name.rfind("painted#", 0) == 0);
    for (int k = 0; k < 3; ++k) {
        const double code = LinearToSrgb(expected[k]) * 1023;
        const double half_step =
            0.5 * (SrgbToLinear((code + 0.5) / 1023) - SrgbToLinear((code - 0.5) / 1023));
        CHECK(std::abs(m.diffuse[k] - expected[k]) <= half_step + 2e-5);
    }
}

}  // namespace

TEST_CASE("glTF base-colour textures are averaged per triangle (nearest: closed form)", "[gltf]") {
    TempDir dir;
    const TestTexture tex = Stripes();
    TexturedDoc doc;
    doc.image = {{"uri", PngDataUri(PngBytes(dir, tex))}};
    doc.mag_filter = 9728;  // NEAREST: texel squares
    doc.factor = {0.8, 1.0, 0.5};
    // Left half: a triangle whose height falls linearly from 1 at u = 0 to 0 at u = 0.5, so it
    // covers column 0 with weight ∫₀^¼ (1 − 2u) du / ¼ = 3/4 and column 1 with 1/4. The right
    // half mirrors it. The third triangle lies at u ∈ [1, 1.5], which MIRRORED_REPEAT reflects
    // onto the right half; REPEAT wraps it onto the left half.
    doc.uvs = {
        {{{0, 0}, {0.5, 0}, {0, 1}}}, {{{1, 0}, {1, 1}, {0.5, 1}}}, {{{1, 0}, {1.5, 0}, {1, 1}}}};
    auto column = [&](int i) {
        return Vec3{tex.Linear(i, 0, 0), tex.Linear(i, 0, 1), tex.Linear(i, 0, 2)};
    };
    const Vec3 f{0.8, 1.0, 0.5};
    const Vec3 left = Times(column(0) * 0.75 + column(1) * 0.25, f);
    const Vec3 right = Times(column(3) * 0.75 + column(2) * 0.25, f);
    SECTION("mirrored repeat") {
        doc.wrap = 33648;
        const Scene s = LoadScene(dir.Write("mirror.gltf", doc.Gltf()));
        REQUIRE(s.surfaces.size() == 3);
        CheckColour(s, 0, left);
        CheckColour(s, 1, right);
        CheckColour(s, 2, right);
        CHECK(s.surfaces[1].material == s.surfaces[2].material);  // same colour, one material
        CHECK(s.surfaces[0].material != s.surfaces[1].material);
        CHECK(s.FindMaterial("painted") >= 0);  // the untextured material stays available
    }
    SECTION("repeat") {
        doc.wrap = 10497;
        const Scene s = LoadScene(dir.Write("repeat.gltf", doc.Gltf()));
        CheckColour(s, 2, left);
    }
    SECTION("clamp to edge") {
        doc.wrap = 33071;
        const Scene s = LoadScene(dir.Write("clamp.gltf", doc.Gltf()));
        CheckColour(s, 2, Times(column(3), f));  // all of u > 1 is the last column
    }
}

TEST_CASE("glTF base-colour textures: bilinear reconstruction integrated exactly", "[gltf]") {
    TempDir dir;
    const TestTexture tex = Mosaic();
    TexturedDoc doc;
    doc.image = {{"uri", PngDataUri(PngBytes(dir, tex))}};
    doc.uvs = {{{{0.1, 0.2}, {0.9, 0.3}, {0.4, 0.95}}},    // most of the texture
               {{{0.3, 0.3}, {0.35, 0.31}, {0.32, 0.4}}},  // inside a few cells
               {{{-0.3, 0.1}, {0.2, -0.2}, {0.6, 1.3}}},   // over the edges: wrap matters
               {{{0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}}}};    // no footprint: the point value
    for (int wrap : {10497, 33071, 33648}) {
        doc.wrap = wrap;
        const Scene s = LoadScene(dir.Write(fmt::format("w{}.gltf", wrap), doc.Gltf()));
        REQUIRE(s.surfaces.size() == 4);
        for (std::size_t t = 0; t < 3; ++t) {
            INFO("wrap " << wrap << " triangle " << t);
            CheckColour(s, t, ReferenceAverage(tex, doc.uvs[t], wrap, false));
        }
        CheckColour(s, 3, Reconstruct(tex, 0.5, 0.5, wrap, false));
    }
}

TEST_CASE("glTF base-colour texture from a GLB buffer view, with TEXCOORD_1", "[gltf]") {
    TempDir dir;
    const TestTexture tex = Stripes();
    const std::string png = PngBytes(dir, tex);
    TexturedDoc doc;
    doc.mag_filter = 9728;
    doc.tex_coord = 1;
    doc.uvs = {{{{0, 0}, {0.5, 0}, {0, 1}}}};
    doc.image = {{"bufferView", 2}, {"mimeType", "image/png"}};
    std::string js = doc.Document("", png.size()).dump();
    while (js.size() % 4) js += ' ';
    std::string bin = doc.Payload() + png;
    while (bin.size() % 4) bin += '\0';
    std::string glb;
    Append(glb, std::uint32_t(0x46546C67));
    Append(glb, std::uint32_t(2));
    Append(glb, std::uint32_t(12 + 8 + js.size() + 8 + bin.size()));
    Append(glb, std::uint32_t(js.size()));
    Append(glb, std::uint32_t(0x4E4F534A));
    glb += js;
    Append(glb, std::uint32_t(bin.size()));
    Append(glb, std::uint32_t(0x004E4942));
    glb += bin;
    const Scene s = LoadScene(WriteBinary(dir, "tex.glb", glb));
    REQUIRE(s.surfaces.size() == 1);
    auto column = [&](int i) {
        return Vec3{tex.Linear(i, 0, 0), tex.Linear(i, 0, 1), tex.Linear(i, 0, 2)};
    };
    CheckColour(s, 0, column(0) * 0.75 + column(1) * 0.25);
}

TEST_CASE("glTF textures that cannot be used fall back to the factor with a warning", "[gltf]") {
    TempDir dir;
    for (int c = 0; c < 3; ++c) {
        TexturedDoc doc;
        doc.factor = {0.25, 0.5, 0.75};
        doc.uvs = {{{{0, 0}, {1, 0}, {0, 1}}}};
        std::string warning;
        if (c == 0) {  // a missing external image
            doc.image = {{"uri", "nowhere.png"}};
            warning = "image could not be read";
        } else if (c == 1) {  // an undecodable image
            doc.image = {{"uri", "data:image/png;base64," + Base64("definitely not a PNG")}};
            warning = "could not be decoded";
        } else {  // no texture coordinates
            doc.image = {{"uri", PngDataUri(PngBytes(dir, Stripes()))}};
            doc.with_texcoords = false;
            warning = "has no TEXCOORD_0";
        }
        const Scene s = LoadScene(dir.Write("fallback.gltf", doc.Gltf()));
        REQUIRE(s.surfaces.size() == 1);
        INFO(warning << ": " << fmt::format("{}", fmt::join(s.warnings, "\n")));
        CHECK(HasWarning(s, warning));
        const Material& m = s.materials[s.surfaces[0].material];
        CHECK(m.name == "painted");
        CHECK(m.diffuse.r == Approx(0.25f));
        CHECK(m.diffuse.b == Approx(0.75f));
    }
}

TEST_CASE("glTF texture colours per material are bounded", "[gltf]") {
    // 96 × 96 random texels with nearest filtering and one small triangle inside each texel:
    // 9216 distinct colours. The first 4096 get their own material, the rest snap to a
    // 16-level grid (at most 16³ more).
    TempDir dir;
    TestTexture tex{96, 96, {}};
    std::uint32_t state = 12345;
    for (int i = 0; i < 96 * 96 * 3; ++i) {
        state = state * 1664525u + 1013904223u;
        tex.rgb.push_back(std::uint8_t(state >> 24));
    }
    TexturedDoc doc;
    doc.image = {{"uri", PngDataUri(PngBytes(dir, tex))}};
    doc.mag_filter = 9728;
    for (int j = 0; j < 96; ++j)
        for (int i = 0; i < 96; ++i) {
            const double u = (i + 0.25) / 96, v = (j + 0.25) / 96, d = 0.5 / 96;
            doc.uvs.push_back({{{u, v}, {u + d, v}, {u, v + d}}});
        }
    const Scene s = LoadScene(dir.Write("many.gltf", doc.Gltf()));
    REQUIRE(s.surfaces.size() == 96 * 96);
    CHECK(HasWarning(s, "more than 4096 distinct texture colours"));
    CHECK(s.materials.size() > 4096);
    CHECK(s.materials.size() <= 1 + 4096 + 16 * 16 * 16);
    // Every triangle's colour is within a coarse step of its texel.
    for (std::size_t t = 0; t < s.surfaces.size(); t += 97) {
        const int i = int(t % 96), j = int(t / 96);
        const Rgb& d = s.materials[s.surfaces[t].material].diffuse;
        for (int k = 0; k < 3; ++k)
            CHECK(std::abs(LinearToSrgb(d[k]) -
                           tex.rgb[std::size_t((j * 96 + i) * 3 + k)] / 255.0) <= 0.5 / 15 + 1e-3);
    }
}

TEST_CASE("glTF textures over huge footprints are sampled (stratified)", "[gltf]") {
    // A triangle spanning 100 × 100 repeats covers far more cells than are integrated exactly;
    // its average is the texture's mean up to the sampling error of 32² stratified samples
    // (each lands on an effectively random texel: σ/32 ≈ 0.01 for these texels).
    TempDir dir;
    const TestTexture tex = Mosaic();
    TexturedDoc doc;
    doc.image = {{"uri", PngDataUri(PngBytes(dir, tex))}};
    doc.uvs = {{{{0, 0}, {100, 0}, {0, 100}}}};
    const Scene s = LoadScene(dir.Write("huge.gltf", doc.Gltf()));
    REQUIRE(s.surfaces.size() == 1);
    Vec3 mean{};
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            mean += Vec3{tex.Linear(i, j, 0), tex.Linear(i, j, 1), tex.Linear(i, j, 2)} / 16.0;
    const Rgb& d = s.materials[s.surfaces[0].material].diffuse;
    INFO("mean " << mean << " got " << d.r << " " << d.g << " " << d.b);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(d[k] - mean[k]) < 0.03);
}

TEST_CASE("glTF base-colour texture from an external PNG file", "[gltf]") {
    TempDir dir;
    const TestTexture tex = Stripes();
    PngBytes(dir, tex);  // writes texture.png into the directory
    TexturedDoc doc;
    doc.mag_filter = 9728;
    doc.uvs = {{{{1, 0}, {1, 1}, {0.5, 1}}}};
    doc.image = {{"uri", "texture.png"}};
    const Scene s = LoadScene(dir.Write("external.gltf", doc.Gltf()));
    REQUIRE(s.surfaces.size() == 1);
    auto column = [&](int i) {
        return Vec3{tex.Linear(i, 0, 0), tex.Linear(i, 0, 1), tex.Linear(i, 0, 2)};
    };
    CheckColour(s, 0, column(3) * 0.75 + column(2) * 0.25);
}

TEST_CASE("glTF base-colour texture from an embedded JPEG", "[gltf]") {
    // A 16 × 8 JPEG (written by tinygltf's stb encoder at quality 100, no chroma subsampling):
    // two flat 8 × 8 blocks, so decoding reproduces the colours to within a code or two.
    tinygltf::Image image;
    image.width = 16;
    image.height = 8;
    image.component = 3;
    image.bits = 8;
    image.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    const std::uint8_t left[3] = {180, 60, 40}, right[3] = {30, 90, 200};
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 16; ++i)
            for (int k = 0; k < 3; ++k) image.image.push_back(i < 8 ? left[k] : right[k]);
    const std::string base = ".", file = "texture.jpg";
    std::string uri;
    REQUIRE(tinygltf::WriteImageData(&base, &file, &image, true, &uri, nullptr));
    REQUIRE(uri.rfind("data:image/jpeg;base64,", 0) == 0);
    TempDir dir;
    TexturedDoc doc;
    doc.mag_filter = 9728;
    doc.uvs = {{{{0.05, 0.1}, {0.4, 0.1}, {0.1, 0.9}}}, {{{0.6, 0.1}, {0.95, 0.2}, {0.7, 0.8}}}};
    doc.image = {{"uri", uri}};
    const Scene s = LoadScene(dir.Write("jpeg.gltf", doc.Gltf()));
    REQUIRE(s.surfaces.size() == 2);
    for (std::size_t t = 0; t < 2; ++t) {
        const std::uint8_t* want = t == 0 ? left : right;
        const Rgb& d = s.materials[s.surfaces[t].material].diffuse;
        for (int k = 0; k < 3; ++k) CHECK(std::abs(LinearToSrgb(d[k]) * 255 - want[k]) < 2.5);
    }
}
