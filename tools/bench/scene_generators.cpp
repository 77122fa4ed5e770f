#include "bench/scene_generators.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/atomic_file.h"
#include "io/png.h"
#include "util/error.h"
#include "util/rng.h"

namespace wavelux::tools {

Scene RandomTrianglesScene(std::size_t triangles, std::uint64_t seed) {
    Scene s;
    s.source = "generated:random-triangles";
    Material wall;
    wall.name = "wall";
    wall.diffuse = Rgb(0.6f);
    const auto w = s.AddMaterial(wall);
    Material lamp;
    lamp.name = "lamp";
    lamp.emission = Rgb(10.0f);
    const auto l = s.AddMaterial(lamp);
    const SourceLocation at{s.source, 0, {}};
    const double L = 10;
    // Room walls facing inward.
    s.AddPolygon({{0, 0, 0}, {0, 0, L}, {L, 0, L}, {L, 0, 0}}, w, "floor", at);
    s.AddPolygon({{0, L, 0}, {L, L, 0}, {L, L, L}, {0, L, L}}, w, "ceiling", at);
    s.AddPolygon({{0, 0, 0}, {0, L, 0}, {0, L, L}, {0, 0, L}}, w, "wall_x0", at);
    s.AddPolygon({{L, 0, 0}, {L, 0, L}, {L, L, L}, {L, L, 0}}, w, "wall_x1", at);
    s.AddPolygon({{0, 0, L}, {0, L, L}, {L, L, L}, {L, 0, L}}, w, "wall_z1", at);
    s.AddPolygon({{0, 0, 0}, {L, 0, 0}, {L, L, 0}, {0, L, 0}}, w, "wall_z0", at);
    s.AddPolygon({{4, L - 0.01, 4}, {6, L - 0.01, 4}, {6, L - 0.01, 6}, {4, L - 0.01, 6}}, l,
                 "lamp", at);
    Rng rng(seed);
    // Side length so the triangles together cover about 3 room volumes' worth of area
    // (mean free path comparable to the room size).
    const double side = std::sqrt(3.0 * 6 * L * L / double(std::max<std::size_t>(triangles, 1)));
    for (std::size_t i = 0; i < triangles; ++i) {
        const Vec3 c{1 + 8 * rng.Uniform(), 1 + 8 * rng.Uniform(), 1 + 8 * rng.Uniform()};
        auto jitter = [&]() {
            return Vec3{(rng.Uniform() - 0.5) * side, (rng.Uniform() - 0.5) * side,
                        (rng.Uniform() - 0.5) * side};
        };
        s.AddPolygon({c + jitter(), c + jitter(), c + jitter()}, w, "shard", at);
    }
    s.Finalize();
    return s;
}

void WriteGridMgf(const std::string& path, std::size_t faces) {
    std::string text = "m white =\n\tc\n\trd .5\n";
    const std::size_t n = std::size_t(std::ceil(std::sqrt(double(faces))));
    std::size_t written = 0;
    for (std::size_t j = 0; j < n && written < faces; ++j) {
        for (std::size_t i = 0; i < n && written < faces; ++i, ++written) {
            text += fmt::format(
                "v a =\n\tp {} {} 0\nv b =\n\tp {} {} 0\nv c =\n\tp {} {} 0\nv d =\n\tp {} {} 0\nf "
                "a b c d\n",
                i, j, i + 1, j, i + 1, j + 1, i, j + 1);
        }
    }
    WriteFileAtomic(path, text);
}

namespace {

template <typename T>
void Put(std::string& out, const T& v) {
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    out.append(raw, sizeof(T));
}

void Pad(std::string& s, char with) {
    while (s.size() % 4) s += with;
}

// PNG bytes of a smooth test pattern (WritePng8 writes files, so go through one).
std::string PatternPng(const std::string& next_to, int size) {
    std::vector<std::uint8_t> rgb;
    rgb.reserve(std::size_t(size) * std::size_t(size) * 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const double u = (x + 0.5) / size, v = (y + 0.5) / size;
            rgb.push_back(std::uint8_t(40 + 180 * u));
            rgb.push_back(std::uint8_t(128 + 100 * std::sin(6.283185307179586 * 3 * v)));
            rgb.push_back(
                std::uint8_t(60 + 120 * (0.5 + 0.5 * std::cos(6.283185307179586 * 5 * u * v))));
        }
    const std::string tmp = next_to + ".texture.png";
    WritePng8(tmp, size, size, rgb);
    std::ifstream in(tmp, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    if (bytes.empty()) throw IoError(tmp, "cannot read back the generated texture");
    return bytes;
}

}  // namespace

void WriteGridGlb(const std::string& path, std::size_t triangles, int texture_size) {
    const std::size_t quads = (triangles + 1) / 2;
    const std::size_t nx =
        std::max<std::size_t>(1, std::size_t(std::ceil(std::sqrt(double(quads)))));
    const std::size_t ny = (quads + nx - 1) / nx;
    const std::size_t vertices = (nx + 1) * (ny + 1);
    std::string bin;
    bin.reserve(vertices * 20 + triangles * 12);
    for (std::size_t j = 0; j <= ny; ++j)
        for (std::size_t i = 0; i <= nx; ++i) {
            Put(bin, float(i));
            Put(bin, float(j));
            Put(bin, 0.0f);
        }
    const std::size_t pos_bytes = bin.size();
    std::size_t written = 0;
    for (std::size_t q = 0; q < quads; ++q) {
        const auto i = std::uint32_t(q % nx), j = std::uint32_t(q / nx);
        const auto row = std::uint32_t(nx + 1);
        const std::uint32_t a = j * row + i, b = a + 1, c = a + row + 1, d = a + row;
        for (const std::uint32_t k : {a, b, c}) Put(bin, k);
        if (++written == triangles) break;
        for (const std::uint32_t k : {a, c, d}) Put(bin, k);
        ++written;
    }
    const std::size_t idx_bytes = bin.size() - pos_bytes;
    using nlohmann::json;
    json views =
        json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos_bytes}},
                     {{"buffer", 0}, {"byteOffset", pos_bytes}, {"byteLength", idx_bytes}}});
    json accessors = json::array(
        {{{"bufferView", 0},
          {"componentType", 5126},
          {"count", vertices},
          {"type", "VEC3"},
          {"min", {0, 0, 0}},
          {"max", {nx, ny, 0}}},
         {{"bufferView", 1}, {"componentType", 5125}, {"count", written * 3}, {"type", "SCALAR"}}});
    json attributes = {{"POSITION", 0}};
    json material = {
        {"name", "grid"},
        {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0}}}};
    json doc = {{"asset", {{"version", "2.0"}, {"generator", "wavelux WriteGridGlb"}}}};
    if (texture_size > 0) {
        const std::size_t uv_offset = bin.size();
        for (std::size_t j = 0; j <= ny; ++j)
            for (std::size_t i = 0; i <= nx; ++i) {
                Put(bin, float(double(i) / double(nx)));
                Put(bin, float(double(j) / double(ny)));
            }
        views.push_back(
            {{"buffer", 0}, {"byteOffset", uv_offset}, {"byteLength", bin.size() - uv_offset}});
        accessors.push_back(
            {{"bufferView", 2}, {"componentType", 5126}, {"count", vertices}, {"type", "VEC2"}});
        attributes["TEXCOORD_0"] = 2;
        Pad(bin, '\0');
        const std::size_t png_offset = bin.size();
        bin += PatternPng(path, texture_size);
        views.push_back(
            {{"buffer", 0}, {"byteOffset", png_offset}, {"byteLength", bin.size() - png_offset}});
        material["pbrMetallicRoughness"]["baseColorFactor"] = {1, 1, 1, 1};
        material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
        doc["images"] = json::array({{{"bufferView", 3}, {"mimeType", "image/png"}}});
        doc["samplers"] = json::array({{{"magFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}});
        doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    }
    Pad(bin, '\0');
    doc["scene"] = 0;
    doc["scenes"] = json::array({{{"nodes", {0}}}});
    doc["nodes"] = json::array({{{"name", "grid"}, {"mesh", 0}}});
    doc["meshes"] = json::array(
        {{{"name", "grid"},
          {"primitives",
           json::array({{{"attributes", attributes}, {"indices", 1}, {"material", 0}}})}}});
    doc["materials"] = json::array({material});
    doc["buffers"] = json::array({{{"byteLength", bin.size()}}});
    doc["bufferViews"] = views;
    doc["accessors"] = accessors;
    std::string js = doc.dump();
    Pad(js, ' ');
    std::string out;
    Put(out, std::uint32_t(0x46546C67));  // "glTF"
    Put(out, std::uint32_t(2));
    Put(out, std::uint32_t(12 + 8 + js.size() + 8 + bin.size()));
    Put(out, std::uint32_t(js.size()));
    Put(out, std::uint32_t(0x4E4F534A));  // "JSON"
    out += js;
    Put(out, std::uint32_t(bin.size()));
    Put(out, std::uint32_t(0x004E4942));  // "BIN\0"
    out += bin;
    WriteFileAtomic(path, out);
}

}  // namespace wavelux::tools
