#pragma once
// Small glTF documents built in the tests (tests/gltf_test.cpp, tests/gltf_textures_test.cpp):
// binary payloads, base64, .gltf text and .glb containers.

#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "test_util.h"

namespace wavelux::test::gltf {

using nlohmann::json;

template <typename T>
void Append(std::string& bytes, const T& v) {
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    bytes.append(raw, sizeof(T));
}
inline std::string Base64(const std::string& in) {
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
inline std::string Payload(std::uint16_t bad_index = 0, bool nan_position = false) {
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
inline json Document(const std::string& uri) {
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
inline std::string GltfText(const std::string& payload) {
    return Document("data:application/octet-stream;base64," + Base64(payload)).dump(1);
}
inline std::string Glb(const std::string& payload) {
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
inline std::string WriteBinary(const TempDir& dir, const std::string& name,
                               const std::string& bytes) {
    const std::string path = dir.File(name);
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path;
}
inline bool HasWarning(const Scene& s, const std::string& part) {
    for (const auto& w : s.warnings)
        if (w.find(part) != std::string::npos) return true;
    return false;
}

}  // namespace wavelux::test::gltf
