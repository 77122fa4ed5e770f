#include "render/gltf_export.h"

#include <meshoptimizer.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "io/atomic_file.h"
#include "io/png.h"
#include "render/camera_rays.h"
#include "render/conforming_mesh.h"
#include "render/lightmap_bake.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/radiosity_system.h"
#include "util/error.h"

namespace wavelux {
namespace {

using json = nlohmann::json;

constexpr std::uint32_t kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr std::uint32_t kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;

// Surfaces drawn together: one glTF primitive (a slice of one mesh's surfaces of one material,
// at most max_primitive_vertices vertices).
struct Primitive {
    std::uint32_t slot = 0;            // material · pages + page
    std::vector<std::uint32_t> parts;  // indices into ConformingMesh::parts
    std::uint64_t vertices = 0, indices = 0;
};

struct MeshGroup {
    std::string name;
    std::vector<Primitive> primitives;
};

// Primitives draw one "slot": a scene material, and with lightmaps one atlas page.
std::vector<MeshGroup> GroupParts(const Scene& scene, const ConformingMesh& mesh,
                                  std::uint64_t max_vertices, const LightmapAtlas* atlas) {
    const std::uint32_t pages = atlas ? std::uint32_t(atlas->pages.size()) : 1;
    std::vector<MeshGroup> groups;
    std::unordered_map<std::string, std::size_t> by_name;
    // Per group, the open primitive of each material.
    std::vector<std::unordered_map<std::uint32_t, std::size_t>> open;
    for (std::uint32_t p = 0; p < mesh.parts.size(); ++p) {
        const Surface& surface = scene.surfaces[mesh.parts[p].surface];
        const std::string name = surface.name.empty() ? "surfaces" : surface.name.str();
        const auto [it, fresh] = by_name.try_emplace(name, groups.size());
        if (fresh) {
            groups.push_back({name, {}});
            open.emplace_back();
        }
        MeshGroup& g = groups[it->second];
        auto& open_of = open[it->second];
        const std::uint64_t v = mesh.parts[p].vertex_count;
        const std::uint32_t key =
            surface.material * pages + (atlas ? atlas->charts[mesh.parts[p].surface].page : 0);
        auto slot = open_of.find(key);
        if (slot == open_of.end() || g.primitives[slot->second].vertices + v > max_vertices) {
            g.primitives.push_back({key, {}, 0, 0});
            slot = open_of.insert_or_assign(key, g.primitives.size() - 1).first;
        }
        Primitive& prim = g.primitives[slot->second];
        prim.parts.push_back(p);
        prim.vertices += v;
        prim.indices += mesh.parts[p].index_count;
    }
    return groups;
}

// Rotation quaternion (x, y, z, w) of the orthonormal right-handed frame with columns
// c0, c1, c2.
std::array<double, 4> Quaternion(const Vec3& c0, const Vec3& c1, const Vec3& c2) {
    const double m00 = c0.x, m11 = c1.y, m22 = c2.z;
    const double trace = m00 + m11 + m22;
    std::array<double, 4> q;
    if (trace > 0) {
        const double s = 2 * std::sqrt(trace + 1);
        q = {(c1.z - c2.y) / s, (c2.x - c0.z) / s, (c0.y - c1.x) / s, 0.25 * s};
    } else if (m00 > m11 && m00 > m22) {
        const double s = 2 * std::sqrt(1 + m00 - m11 - m22);
        q = {0.25 * s, (c1.x + c0.y) / s, (c2.x + c0.z) / s, (c1.z - c2.y) / s};
    } else if (m11 > m22) {
        const double s = 2 * std::sqrt(1 + m11 - m00 - m22);
        q = {(c1.x + c0.y) / s, 0.25 * s, (c2.y + c1.z) / s, (c2.x - c0.z) / s};
    } else {
        const double s = 2 * std::sqrt(1 + m22 - m00 - m11);
        q = {(c2.x + c0.z) / s, (c2.y + c1.z) / s, 0.25 * s, (c0.y - c1.x) / s};
    }
    const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& x : q) x /= len;
    return q;
}

json CameraNode(const Camera& camera, const Bounds3& bounds, json& cameras) {
    const Vec3 forward = Normalize(camera.target - camera.eye);
    const Vec3 right = Normalize(Cross(forward, camera.up));
    const Vec3 up = Cross(right, forward);
    const double diagonal = bounds.Empty() ? 1.0 : Length(bounds.Diagonal());
    const double reach = Length(camera.eye - bounds.Center()) + diagonal;
    const double znear = camera.near_clip > 0 ? camera.near_clip : 1e-3 * reach;
    cameras.push_back({{"name", "camera"},
                       {"type", "perspective"},
                       {"perspective",
                        {{"yfov", camera.fov_deg * std::numbers::pi / 180.0},
                         {"aspectRatio", double(camera.width) / double(camera.height)},
                         {"znear", znear},
                         {"zfar", 2 * reach}}}});
    const auto q = Quaternion(right, up, -forward);
    return {{"name", "camera"},
            {"camera", cameras.size() - 1},
            {"rotation", {q[0], q[1], q[2], q[3]}},
            {"translation", {camera.eye.x, camera.eye.y, camera.eye.z}},
            {"extras", {{"width", camera.width}, {"height", camera.height}}}};
}

// Boxes of the cluster nodes of levels below `levels`, as [min x, y, z, max x, y, z, level].
json ClusterBoxes(const Hierarchy& h, int levels) {
    json boxes = json::array();
    std::vector<Bounds3> bounds(h.size());
    for (NodeId id = 0; id < h.size(); ++id) {
        if (h.IsElement(id)) {
            if (h.node(id).level == 0) bounds[id] = h.shape(id).ToPolygon().Bounds();
            continue;
        }
        // Clusters are added after their children, so their bounds are known here.
        for (NodeId c : h.Children(id)) bounds[id].Extend(bounds[c]);
        if (h.node(id).level < levels && !bounds[id].Empty()) {
            const Bounds3& b = bounds[id];
            boxes.push_back(
                {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z, int(h.node(id).level)});
        }
    }
    return boxes;
}

template <typename T>
void Append(std::string& buffer, const std::vector<T>& values) {
    buffer.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

void PadTo4(std::string& s, char pad) {
    while (s.size() % 4) s.push_back(pad);
}

// The automatic rule: compress when the plain vertex and index data pass 64 MiB, so small
// exports stay readable by every viewer and large ones stay small.
bool UseMeshopt(GltfCompression compression, std::uint64_t plain_bytes) {
    if (compression == GltfCompression::Auto) return plain_bytes > (std::uint64_t(1) << 26);
    return compression == GltfCompression::Meshopt;
}

std::string EncodeVertices(const char* data, std::uint64_t count, std::size_t stride) {
    std::string out(meshopt_encodeVertexBufferBound(count, stride), '\0');
    out.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(out.data()), out.size(),
                                          data, count, stride));
    return out;
}

// Indices are triangle lists, local to their primitives (meshoptimizer encodes any list).
std::string EncodeIndices(const char* data, std::uint64_t count) {
    std::vector<unsigned int> indices(count);
    std::memcpy(indices.data(), data, count * sizeof(unsigned int));
    std::string out(meshopt_encodeIndexBufferBound(count, std::size_t(count)), '\0');
    out.resize(meshopt_encodeIndexBuffer(reinterpret_cast<unsigned char*>(out.data()), out.size(),
                                         indices.data(), count));
    return out;
}

std::uint16_t Unorm16(float x) {
    if (!(x > 0)) return 0;
    if (x >= 1) return 65535;
    return std::uint16_t(std::lround(x * 65535.0f));
}

}  // namespace

std::string BuildGlb(const RadiositySystem& system, const Camera& camera,
                     const GltfExportSettings& settings, Interrupter* interrupter,
                     GltfExportSummary* summary) {
    const Scene& scene = system.scene();
    const int extra =
        settings.extra_levels >= 0 ? settings.extra_levels : DisplayExtraLevels(system);
    const ConformingMesh mesh = BuildConformingMesh(system, extra, interrupter);
    const BakedLightmaps* lightmaps = settings.lightmaps;
    const LightmapAtlas* atlas = lightmaps ? &lightmaps->atlas : nullptr;
    const std::uint32_t pages = atlas ? std::uint32_t(atlas->pages.size()) : 1;
    const std::vector<MeshGroup> groups =
        GroupParts(scene, mesh, std::max<std::uint64_t>(1, settings.max_primitive_vertices), atlas);

    // Sizes first: refuse before building what GLB cannot hold (32-bit lengths).
    const std::uint64_t vertices = mesh.positions.size(), indices = mesh.indices.size();
    const std::uint64_t bin_bytes = vertices * (12 + 8 + 12 + (atlas ? 8 : 0)) + indices * 4;
    if (bin_bytes > std::numeric_limits<std::uint32_t>::max() - (std::uint64_t(1) << 26))
        throw SettingsError(
            "the glTF export would hold " + std::to_string(bin_bytes >> 20) + " MiB for " +
            std::to_string(mesh.cells) +
            " elements, past the 4 GiB a GLB file can hold; export a coarser solution (a "
            "larger --eps or --min-area)");

    json doc;
    doc["asset"] = {{"version", "2.0"}, {"generator", "wavelux"}};
    doc["extensionsUsed"] = {"KHR_materials_unlit"};
    // The materials the mesh uses, in scene order (with lightmaps, one per material and page,
    // showing the page as an unlit base colour through TEXCOORD_1).
    std::vector<std::int64_t> material_index(scene.materials.size() * pages, -1);
    for (const MeshGroup& g : groups)
        for (const Primitive& p : g.primitives) material_index[p.slot] = 0;
    json materials = json::array();
    for (std::size_t k = 0; k < material_index.size(); ++k) {
        if (material_index[k] < 0) continue;
        material_index[k] = std::int64_t(materials.size());
        const Material& m = scene.materials[k / pages];
        json pbr = {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                    {"metallicFactor", 0.0},
                    {"roughnessFactor", 1.0}};
        if (atlas) pbr["baseColorTexture"] = {{"index", k % pages}, {"texCoord", 1}};
        materials.push_back(
            {{"name",
              pages > 1 ? m.name + " (lightmap " + std::to_string(k % pages) + ")" : m.name},
             {"pbrMetallicRoughness", pbr},
             {"extensions", {{"KHR_materials_unlit", json::object()}}}});
    }
    if (!materials.empty()) doc["materials"] = materials;

    // One buffer view per attribute; primitives' accessors are slices of them. The second
    // holds COLOR_0, or with lightmaps TEXCOORD_1 (a base colour texture would be multiplied
    // by COLOR_0: the texture carries the light alone); both take 8 bytes a vertex.
    std::vector<Vec3f> positions;
    std::vector<std::uint16_t> colors;
    std::vector<Rgb> radiance;
    std::vector<float> texcoords;
    std::vector<float> parameters;  // TEXCOORD_0 with lightmaps: the surface parameter
    std::vector<std::uint32_t> index_data;
    positions.reserve(vertices);
    if (atlas)
        texcoords.reserve(2 * vertices), parameters.reserve(2 * vertices);
    else
        colors.reserve(4 * vertices);
    radiance.reserve(vertices);
    index_data.reserve(indices);
    const float scale = float(std::pow(2.0, settings.exposure));
    json accessors = json::array(), meshes = json::array(), nodes = json::array();
    std::uint64_t primitive_count = 0;
    for (const MeshGroup& g : groups) {
        json prims = json::array();
        for (const Primitive& prim : g.primitives) {
            const std::uint64_t first_vertex = positions.size(), first_index = index_data.size();
            Vec3f lo(std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                     std::numeric_limits<float>::max());
            Vec3f hi = -lo;
            for (std::uint32_t p : prim.parts) {
                const ConformingMesh::Part& part = mesh.parts[p];
                const std::uint32_t base = std::uint32_t(positions.size() - first_vertex);
                for (std::uint64_t v = part.first_vertex; v < part.first_vertex + part.vertex_count;
                     ++v) {
                    const Vec3f& x = mesh.positions[v];
                    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
                    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
                    positions.push_back(x);
                    const Rgb& l = mesh.radiance[v];
                    radiance.push_back(l);
                    if (atlas) {
                        const SurfaceParameter& uv = mesh.parameters[v];
                        const Vec2 t = atlas->TexCoord(part.surface, uv.u, uv.v);
                        texcoords.insert(texcoords.end(), {float(t.x), float(t.y)});
                        parameters.insert(parameters.end(), {uv.u, uv.v});
                    } else {
                        colors.insert(colors.end(), {Unorm16(l.r * scale), Unorm16(l.g * scale),
                                                     Unorm16(l.b * scale), 65535});
                    }
                }
                for (std::uint64_t i = part.first_index; i < part.first_index + part.index_count;
                     ++i)
                    index_data.push_back(base + mesh.indices[i]);
            }
            const std::uint64_t count = positions.size() - first_vertex;
            const std::size_t a = accessors.size();
            accessors.push_back({{"bufferView", 0},
                                 {"byteOffset", first_vertex * 12},
                                 {"componentType", kFloat},
                                 {"count", count},
                                 {"type", "VEC3"},
                                 {"min", {lo.x, lo.y, lo.z}},
                                 {"max", {hi.x, hi.y, hi.z}}});
            if (atlas)
                accessors.push_back({{"bufferView", 1},
                                     {"byteOffset", first_vertex * 8},
                                     {"componentType", kFloat},
                                     {"count", count},
                                     {"type", "VEC2"}});
            else
                accessors.push_back({{"bufferView", 1},
                                     {"byteOffset", first_vertex * 8},
                                     {"componentType", kUnsignedShort},
                                     {"normalized", true},
                                     {"count", count},
                                     {"type", "VEC4"}});
            accessors.push_back({{"bufferView", 2},
                                 {"byteOffset", first_vertex * 12},
                                 {"componentType", kFloat},
                                 {"count", count},
                                 {"type", "VEC3"}});
            accessors.push_back({{"bufferView", 3},
                                 {"byteOffset", first_index * 4},
                                 {"componentType", kUnsignedInt},
                                 {"count", index_data.size() - first_index},
                                 {"type", "SCALAR"}});
            json attributes = {{"POSITION", a}, {"_RADIANCE", a + 2}};
            attributes[atlas ? "TEXCOORD_1" : "COLOR_0"] = a + 1;
            if (atlas) {
                // glTF numbers texture coordinates from 0: the lightmap's TEXCOORD_1 comes
                // with the surface parameter (u, v), for material textures.
                accessors.push_back({{"bufferView", 4},
                                     {"byteOffset", first_vertex * 8},
                                     {"componentType", kFloat},
                                     {"count", count},
                                     {"type", "VEC2"}});
                attributes["TEXCOORD_0"] = a + 4;
            }
            prims.push_back({{"attributes", attributes},
                             {"indices", a + 3},
                             {"material", material_index[prim.slot]},
                             {"mode", 4}});
            ++primitive_count;
        }
        meshes.push_back({{"name", g.name}, {"primitives", prims}});
        nodes.push_back({{"name", g.name}, {"mesh", meshes.size() - 1}});
    }
    json cameras = json::array();
    nodes.push_back(CameraNode(camera, scene.Bounds(), cameras));
    json scene_nodes = json::array();
    for (std::size_t n = 0; n < nodes.size(); ++n) scene_nodes.push_back(n);

    std::string bin;
    bin.reserve(bin_bytes);
    const std::uint64_t views[5] = {positions.size() * 12, colors.size() * 2 + texcoords.size() * 4,
                                    radiance.size() * 12, index_data.size() * 4,
                                    parameters.size() * 4};
    Append(bin, positions);
    Append(bin, colors);
    Append(bin, texcoords);
    Append(bin, radiance);
    Append(bin, index_data);
    Append(bin, parameters);
    json buffer_views = json::array();
    const bool meshopt = UseMeshopt(settings.compression, bin.size());
    // EXT_meshopt_compression: each view's bytes encoded by meshoptimizer into the GLB's
    // buffer; the views themselves describe the decoded layout in a second, data-less
    // fallback buffer.
    std::string packed;
    std::uint64_t offset = 0;
    // Vertex views are shared by many accessors, which glTF allows only with a byte stride.
    const int strides[5] = {12, 8, 12, 4, 8};
    for (int v = 0; v < (atlas ? 5 : 4); ++v) {
        json view = {{"buffer", meshopt ? 1 : 0},
                     {"byteOffset", offset},
                     {"byteLength", views[v]},
                     {"target", v == 3 ? kElementArrayBuffer : kArrayBuffer}};
        if (v != 3) view["byteStride"] = strides[v];
        if (meshopt) {
            const std::uint64_t count = views[v] / std::uint64_t(strides[v]);
            const std::string encoded =
                v == 3 ? EncodeIndices(bin.data() + offset, count)
                       : EncodeVertices(bin.data() + offset, count, std::size_t(strides[v]));
            view["extensions"] = {{"EXT_meshopt_compression",
                                   {{"buffer", 0},
                                    {"byteOffset", packed.size()},
                                    {"byteLength", encoded.size()},
                                    {"byteStride", strides[v]},
                                    {"count", count},
                                    {"mode", v == 3 ? "TRIANGLES" : "ATTRIBUTES"}}}};
            packed += encoded;
            PadTo4(packed, '\0');
        }
        buffer_views.push_back(view);
        offset += views[v];
    }
    const std::uint64_t decoded_bytes = bin.size();
    if (meshopt) {
        bin = std::move(packed);
        doc["extensionsUsed"].push_back("EXT_meshopt_compression");
        doc["extensionsRequired"] = {"EXT_meshopt_compression"};
    }
    if (atlas && !accessors.empty()) {
        // The pages as PNG (the display's tone curve at `exposure`), embedded; sampled
        // linearly without mipmaps, so a chart's gutter is all a texel lookup reaches.
        json images = json::array(), textures = json::array();
        for (std::uint32_t p = 0; p < pages; ++p) {
            const Image& page = lightmaps->pages[p];
            const std::string png =
                EncodePng8("lightmap " + std::to_string(p), page.width, page.height,
                           EncodePreviewRgb8(page, settings.exposure));
            buffer_views.push_back(
                {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", png.size()}});
            bin += png;
            PadTo4(bin, '\0');
            images.push_back({{"bufferView", buffer_views.size() - 1},
                              {"mimeType", "image/png"},
                              {"name", "lightmap " + std::to_string(p)}});
            textures.push_back({{"source", p}, {"sampler", 0}});
        }
        doc["images"] = images;
        doc["textures"] = textures;
        doc["samplers"] = {
            {{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}};
    }
    if (!accessors.empty()) {
        doc["accessors"] = accessors;
        doc["bufferViews"] = buffer_views;
        doc["buffers"] = {{{"byteLength", bin.size()}}};
        if (meshopt)
            doc["buffers"].push_back(
                {{"byteLength", decoded_bytes},
                 {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
        doc["meshes"] = meshes;
    }
    doc["cameras"] = cameras;
    doc["nodes"] = nodes;
    json extras = {{"generator", "wavelux"},
                   {"source", scene.source},
                   {"exposure", settings.exposure},
                   {"radiance", "_RADIANCE: linear radiance, W/(m^2 sr)"},
                   {"color",
                    "COLOR_0: clamp(radiance * 2^exposure, 0, 1), linear; sRGB encoding is "
                    "left to the viewer"},
                   {"elements", mesh.cells}};
    if (atlas) {
        json pages_json = json::array();
        for (std::uint32_t p = 0; p < pages; ++p)
            pages_json.push_back(
                {{"width", atlas->pages[p].width},
                 {"height", atlas->pages[p].height},
                 {"file", p < settings.lightmap_files.size() ? settings.lightmap_files[p] : ""}});
        extras["lightmaps"] = {{"texcoord", "TEXCOORD_1"},
                               {"texels_per_metre", atlas->texels_per_metre},
                               {"gutter", atlas->gutter},
                               {"pages", pages_json},
                               {"images",
                                "embedded PNG: the display's tone curve at the export's exposure; "
                                "the linear radiance is in the files"}};
    }
    const json boxes = ClusterBoxes(system.hierarchy(), settings.cluster_levels);
    if (!boxes.empty()) extras["clusters"] = boxes;
    doc["scenes"] = {
        {{"name", scene.source}, {"nodes", scene_nodes}, {"extras", {{"wavelux", extras}}}}};
    doc["scene"] = 0;

    std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
    PadTo4(text, ' ');
    PadTo4(bin, '\0');
    const std::uint64_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
    if (total > std::numeric_limits<std::uint32_t>::max())
        throw SettingsError("the glTF export would be " + std::to_string(total >> 20) +
                            " MiB, past the 4 GiB a GLB file can hold");
    std::string glb;
    glb.reserve(total);
    auto u32 = [&glb](std::uint32_t x) { glb.append(reinterpret_cast<const char*>(&x), 4); };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(std::uint32_t(total));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);  // "JSON"
    glb += text;
    if (!bin.empty()) {
        u32(std::uint32_t(bin.size()));
        u32(0x004E4942);  // "BIN\0"
        glb += bin;
    }
    if (summary) {
        summary->cells = mesh.cells;
        summary->vertices = vertices;
        summary->triangles = indices / 3;
        summary->meshes = groups.size();
        summary->primitives = primitive_count;
        summary->bytes = glb.size();
        summary->compressed = meshopt;
    }
    return glb;
}

GltfExportSummary ExportGltf(const RadiositySystem& system, const Camera& camera,
                             const GltfExportSettings& settings, const std::string& path,
                             Interrupter* interrupter) {
    GltfExportSummary summary;
    const std::string glb = BuildGlb(system, camera, settings, interrupter, &summary);
    WriteFileAtomic(path, glb);
    return summary;
}

}  // namespace wavelux
