// glTF 2.0 loading (.gltf and .glb) through tinygltf. tinygltf parses the container and
// decodes buffers; this file walks the default scene's node hierarchy, converts triangle
// primitives to world-space surfaces and maps the metallic-roughness materials onto the
// diffuse + GGX model (see README "glTF").
//
// Material mapping (c = baseColorFactor.rgb, m = metallicFactor, r = roughnessFactor):
//   diffuse   = c · (1 − m)
//   ggx       = {reflectance c · m, roughness α = r²} when m > 0
//   emission  = emissiveFactor · KHR_materials_emissive_strength (linear radiance)
//   two_sided = doubleSided
// Reflectances are clamped into [0, 1) and α into [1e-3, 1] with a warning.
//
// Base-colour textures: wavelux materials are per surface, so a textured material becomes one
// material per distinct per-triangle colour: c times the texture's average over the triangle
// (gltf_textures.h), quantized to kColourLevels steps per channel on the sRGB curve, names a
// derived material "<material>#<r>,<g>,<b>" (the codes); a material gets at most
// kMaxTextureColours such colours, after which new colours snap to a 16-level grid (at most
// 16³ more). A missing or undecodable image falls back to the factors with a warning.

#include <tiny_gltf.h>

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "scene/gltf_textures.h"
#include "scene/loader.h"
#include "util/math.h"

namespace wavelux::gltf {
namespace {

// The most elements one accessor may have (a triangle mesh of 10⁸ vertices).
constexpr std::size_t kMaxAccessorCount = 100000000;

constexpr float kMaxReflectance = 0.999f;
constexpr float kMinRoughness = 1e-3f;
// Texture colours (see the top of the file).
constexpr int kColourLevels = 1023;
constexpr std::size_t kMaxTextureColours = 4096;
constexpr int kCoarseLevels = 15;

// Column-major 4×4 affine transform, as glTF stores it.
using Mat4 = std::array<double, 16>;

Mat4 Identity() {
    Mat4 m{};
    m[0] = m[5] = m[10] = m[15] = 1;
    return m;
}

Mat4 Mul(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    return r;
}

Vec3 TransformPoint(const Mat4& m, const Vec3& p) {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
            m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Vec3 TransformVector(const Mat4& m, const Vec3& v) {
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z,
            m[2] * v.x + m[6] * v.y + m[10] * v.z};
}

// Determinant of the upper-left 3×3 block (its sign tells whether winding flips).
// A surface normal under m's linear part M: det(M)·M⁻ᵀ·n, with columns b × c, c × a, a × b of
// M = [a b c], times the sign of det(M) so that it keeps pointing the same way (not normalized).
Vec3 TransformNormal(const Mat4& m, const Vec3& n) {
    const Vec3 a{m[0], m[1], m[2]}, b{m[4], m[5], m[6]}, c{m[8], m[9], m[10]};
    const Vec3 t = Cross(b, c) * n.x + Cross(c, a) * n.y + Cross(a, b) * n.z;
    return Dot(a, Cross(b, c)) < 0 ? -t : t;
}

double Det3(const Mat4& m) {
    return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
           m[8] * (m[1] * m[6] - m[5] * m[2]);
}

class GltfReader {
  public:
    GltfReader(const std::string& path, const tinygltf::Model& model, const ImageBytes& images,
               Scene& scene)
        : path_(path),
          model_(model),
          scene_(scene),
          textures_(model, images, [this](const std::string& message) { Warn(false, message); }) {}

    void Run() {
        Warn(model_.lights.empty() && !Uses("KHR_lights_punctual"),
             "punctual lights are not supported (area emitters only)");
        for (const std::string& ext : model_.extensionsRequired) {
            if (ext != "KHR_materials_emissive_strength")
                Warn(false, fmt::format("required extension '{}' is not supported", ext));
        }
        ReadMaterials();
        std::vector<int> roots;
        std::string roots_path;
        if (!model_.scenes.empty()) {
            int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (s >= int(model_.scenes.size()))
                Fail("/scene", fmt::format("default scene {} does not exist", s));
            roots = model_.scenes[std::size_t(s)].nodes;
            roots_path = fmt::format("/scenes/{}/nodes", s);
        } else {
            // No scenes: every node that is nobody's child is a root.
            std::vector<bool> is_child(model_.nodes.size(), false);
            for (const auto& n : model_.nodes)
                for (int c : n.children)
                    if (c >= 0 && c < int(is_child.size())) is_child[std::size_t(c)] = true;
            for (std::size_t i = 0; i < is_child.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
            roots_path = "/nodes";
        }
        for (std::size_t i = 0; i < roots.size(); ++i)
            VisitNode(roots[i], Identity(), fmt::format("{}/{}", roots_path, i));
    }

  private:
    [[noreturn]] void Fail(const std::string& json_path, const std::string& what) const {
        throw SceneError({path_, 0, json_path}, what);
    }
    // Adds `message` once unless `ok`.
    void Warn(bool ok, const std::string& message) {
        if (ok || !warned_.insert(message).second) return;
        scene_.warnings.push_back(fmt::format("{}: {}", path_, message));
    }
    bool Uses(const std::string& ext) const {
        for (const auto& e : model_.extensionsUsed)
            if (e == ext) return true;
        return false;
    }

    Rgb ClampReflectance(Rgb c, const std::string& what, const std::string& mat_name,
                         bool warn = true) {
        bool clamped = false;
        for (int i = 0; i < 3; ++i) {
            if (!std::isfinite(c[i]) || c[i] < 0) c[i] = 0, clamped = true;
            if (c[i] > kMaxReflectance) c[i] = kMaxReflectance, clamped = true;
        }
        Warn(!clamped || !warn,
             fmt::format("material '{}': {} clamped into [0, 1)", mat_name, what));
        return c;
    }

    void ReadMaterials() {
        std::set<std::string> used_names;
        bool other_textures = false;
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const tinygltf::Material& src = model_.materials[i];
            const std::string jp = fmt::format("/materials/{}", i);
            Material m;
            m.name = src.name.empty() ? fmt::format("material_{}", i) : src.name;
            if (!used_names.insert(m.name).second) m.name = fmt::format("{}#{}", m.name, i);
            m.origin = {path_, 0, jp};
            const auto& pbr = src.pbrMetallicRoughness;
            Rgb base(1.0f);
            if (pbr.baseColorFactor.size() >= 3)
                base = Rgb(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                           float(pbr.baseColorFactor[2]));
            const float metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
            const float rough = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
            // With a base-colour texture the factor only scales it (1 by default): clamping the
            // untextured fallback is not worth a warning.
            const bool textured = pbr.baseColorTexture.index >= 0;
            m.diffuse = ClampReflectance(base * (1.0f - metallic), "diffuse", m.name, !textured);
            if (metallic > 0) {
                GgxLobe g;
                g.reflectance =
                    ClampReflectance(base * metallic, "ggx reflectance", m.name, !textured);
                g.roughness = rough * rough;
                if (g.roughness < kMinRoughness) {
                    Warn(false, fmt::format("material '{}': ggx roughness raised to {}", m.name,
                                            kMinRoughness));
                    g.roughness = kMinRoughness;
                }
                m.ggx = g;
            }
            float strength = 1;
            auto it = src.extensions.find("KHR_materials_emissive_strength");
            if (it != src.extensions.end() && it->second.Has("emissiveStrength")) {
                const tinygltf::Value& v = it->second.Get("emissiveStrength");
                if (!v.IsNumber() || !(v.GetNumberAsDouble() >= 0))
                    Fail(jp + "/extensions/KHR_materials_emissive_strength/emissiveStrength",
                         "emissiveStrength must be a non-negative number");
                strength = float(v.GetNumberAsDouble());
            }
            if (src.emissiveFactor.size() >= 3)
                m.emission = Rgb(float(src.emissiveFactor[0]), float(src.emissiveFactor[1]),
                                 float(src.emissiveFactor[2])) *
                             strength;
            m.two_sided = src.doubleSided;
            other_textures = other_textures || src.emissiveTexture.index >= 0 ||
                             pbr.metallicRoughnessTexture.index >= 0;
            if (src.alphaMode != "OPAQUE")
                Warn(false, fmt::format("material '{}': alphaMode {} is treated as OPAQUE", m.name,
                                        src.alphaMode));
            ValidateMaterial(m);
            MaterialInfo info;
            info.factor = base;
            info.metallic = metallic;
            info.texture = pbr.baseColorTexture.index;
            info.texcoord = pbr.baseColorTexture.texCoord;
            if (info.texture >= 0) {
                info.proto = m;
                Warn(pbr.baseColorTexture.extensions.count("KHR_texture_transform") == 0,
                     "KHR_texture_transform is ignored (texture coordinates are used as given)");
            }
            material_index_.push_back(scene_.AddMaterial(std::move(m)));
            infos_.push_back(std::move(info));
        }
        Warn(!other_textures,
             "emissive and metallic-roughness textures are ignored (their factors are used)");
    }

    // Per glTF material: what a base-colour texture needs.
    struct MaterialInfo {
        Rgb factor{1.0f};
        float metallic = 0;
        int texture = -1, texcoord = 0;
        Material proto;  // the material before texturing (name, emission, sidedness, lobes)
        std::unordered_map<std::uint32_t, std::uint32_t> derived;  // colour code → material
        std::size_t fine_colours = 0;
        bool coarse = false;  // the fine colours are used up
        std::uint32_t last_key = ~0u, last_material = 0;
    };

    // The derived material of glTF material `mi` for base colour c (factor × texture average).
    std::uint32_t DerivedMaterial(std::size_t mi, const std::array<double, 3>& c) {
        MaterialInfo& info = infos_[mi];
        std::array<int, 3> q;
        for (std::size_t k = 0; k < 3; ++k)
            q[k] = int(std::lround(SrgbEncode(std::clamp(c[k], 0.0, 1.0)) * kColourLevels));
        auto key = [](const std::array<int, 3>& v) {
            return std::uint32_t(v[0]) << 20 | std::uint32_t(v[1]) << 10 | std::uint32_t(v[2]);
        };
        // Neighbouring triangles often share a colour: try the previous one first.
        const std::uint32_t fine = key(q);
        if (fine == info.last_key) return info.last_material;
        const std::uint32_t index = FindOrMakeDerived(info, q, fine);
        info.last_key = fine;
        info.last_material = index;
        return index;
    }

    std::uint32_t FindOrMakeDerived(MaterialInfo& info, std::array<int, 3> q, std::uint32_t fine) {
        auto key = [](const std::array<int, 3>& v) {
            return std::uint32_t(v[0]) << 20 | std::uint32_t(v[1]) << 10 | std::uint32_t(v[2]);
        };
        if (auto it = info.derived.find(fine); it != info.derived.end()) return it->second;
        if (info.fine_colours >= kMaxTextureColours) {
            if (!info.coarse) {
                info.coarse = true;
                Warn(false, fmt::format("material '{}': more than {} distinct texture colours; "
                                        "further triangles use a {}-level colour grid",
                                        info.proto.name, kMaxTextureColours, kCoarseLevels + 1));
            }
            for (int& v : q)
                v = int(std::lround(std::lround(double(v) * kCoarseLevels / kColourLevels) *
                                    double(kColourLevels) / kCoarseLevels));
            if (auto it = info.derived.find(key(q)); it != info.derived.end()) return it->second;
        } else {
            ++info.fine_colours;
        }
        if (material_names_.empty())
            for (const Material& m : scene_.materials) material_names_.insert(m.name);
        Material m = info.proto;
        m.name = fmt::format("{}#{},{},{}", info.proto.name, q[0], q[1], q[2]);
        for (int k = 2; material_names_.count(m.name); ++k)
            m.name = fmt::format("{}#{},{},{}~{}", info.proto.name, q[0], q[1], q[2], k);
        material_names_.insert(m.name);
        Rgb colour;
        for (int k = 0; k < 3; ++k)
            colour[k] = float(SrgbDecode(double(q[std::size_t(k)]) / kColourLevels));
        m.diffuse =
            ClampReflectance(colour * (1.0f - info.metallic), "textured diffuse", info.proto.name);
        if (m.ggx)
            m.ggx->reflectance = ClampReflectance(colour * info.metallic,
                                                  "textured ggx reflectance", info.proto.name);
        // Names are unique by construction: append directly (AddMaterial searches linearly).
        scene_.materials.push_back(std::move(m));
        const auto index = std::uint32_t(scene_.materials.size() - 1);
        info.derived.emplace(key(q), index);
        return index;
    }

    std::uint32_t DefaultMaterial() {
        if (!default_material_) {
            Material m;
            m.name = "default";
            m.diffuse = Rgb(0.5f);
            m.origin = {path_, 0, {}};
            Warn(false, "primitives without a material use 'default' (diffuse 0.5)");
            default_material_ = scene_.AddMaterial(std::move(m));
        }
        return *default_material_;
    }

    Mat4 LocalTransform(const tinygltf::Node& n, const std::string& jp) const {
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16) Fail(jp + "/matrix", "expected 16 numbers");
            Mat4 m;
            for (int i = 0; i < 16; ++i) m[std::size_t(i)] = n.matrix[std::size_t(i)];
            return m;
        }
        Mat4 t = Identity(), r = Identity(), s = Identity();
        if (!n.translation.empty()) {
            if (n.translation.size() != 3) Fail(jp + "/translation", "expected 3 numbers");
            t[12] = n.translation[0], t[13] = n.translation[1], t[14] = n.translation[2];
        }
        if (!n.rotation.empty()) {
            if (n.rotation.size() != 4) Fail(jp + "/rotation", "expected 4 numbers");
            double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
            const double len = std::sqrt(x * x + y * y + z * z + w * w);
            if (!(len > 0)) Fail(jp + "/rotation", "quaternion must be non-zero");
            x /= len, y /= len, z /= len, w /= len;
            r[0] = 1 - 2 * (y * y + z * z), r[1] = 2 * (x * y + z * w), r[2] = 2 * (x * z - y * w);
            r[4] = 2 * (x * y - z * w), r[5] = 1 - 2 * (x * x + z * z), r[6] = 2 * (y * z + x * w);
            r[8] = 2 * (x * z + y * w), r[9] = 2 * (y * z - x * w), r[10] = 1 - 2 * (x * x + y * y);
        }
        if (!n.scale.empty()) {
            if (n.scale.size() != 3) Fail(jp + "/scale", "expected 3 numbers");
            s[0] = n.scale[0], s[5] = n.scale[1], s[10] = n.scale[2];
        }
        return Mul(t, Mul(r, s));
    }

    void VisitNode(int index, const Mat4& parent, const std::string& ref_path) {
        if (index < 0 || index >= int(model_.nodes.size()))
            Fail(ref_path, fmt::format("node index {} out of range", index));
        if (!on_path_.insert(index).second)
            Fail(ref_path, fmt::format("node {} is its own ancestor", index));
        const tinygltf::Node& n = model_.nodes[std::size_t(index)];
        const std::string jp = fmt::format("/nodes/{}", index);
        const Mat4 world = Mul(parent, LocalTransform(n, jp));
        for (double v : world)
            if (!std::isfinite(v)) Fail(jp, "non-finite node transform");
        if (n.mesh >= 0) {
            if (n.mesh >= int(model_.meshes.size()))
                Fail(jp + "/mesh", fmt::format("mesh index {} out of range", n.mesh));
            AddMesh(n.mesh, world, n.name);
        }
        if (n.camera >= 0) {
            if (n.camera >= int(model_.cameras.size()))
                Fail(jp + "/camera", fmt::format("camera index {} out of range", n.camera));
            TakeCamera(model_.cameras[std::size_t(n.camera)], world);
        }
        Warn(n.skin < 0, "skins are ignored (meshes use their bind pose)");
        for (std::size_t c = 0; c < n.children.size(); ++c)
            VisitNode(n.children[c], world, fmt::format("{}/children/{}", jp, c));
        on_path_.erase(index);
    }

    void TakeCamera(const tinygltf::Camera& cam, const Mat4& world) {
        if (cam.type != "perspective") {
            Warn(false, fmt::format("{} cameras are ignored", cam.type));
            return;
        }
        if (camera_taken_) return;
        if (!(cam.perspective.yfov > 0 && cam.perspective.yfov < kPi)) {
            Warn(false, "a perspective camera with yfov outside (0, π) is ignored");
            return;
        }
        camera_taken_ = true;
        Camera c;
        c.eye = TransformPoint(world, {0, 0, 0});
        const Vec3 forward = TransformVector(world, {0, 0, -1});
        const Vec3 up = TransformVector(world, {0, 1, 0});
        if (!(Length(forward) > 0) || !(Length(up) > 0)) {
            Warn(false, "a camera with a degenerate transform is ignored");
            return;
        }
        c.target = c.eye + Normalize(forward);
        c.up = Normalize(up);
        c.fov_deg = cam.perspective.yfov * 180.0 / kPi;
        c.height = 512;
        c.width = cam.perspective.aspectRatio > 0
                      ? std::max(1, int(std::lround(512 * cam.perspective.aspectRatio)))
                      : 512;
        scene_.camera = c;
        scene_.has_camera = true;
    }

    // Reads component `k` of element `i` of an accessor as a double (normalized integer
    // types map to [0, 1] or [−1, 1]).
    struct View {
        const unsigned char* data = nullptr;  // first element; null for an all-zero accessor
        std::size_t stride = 0, count = 0;
        int components = 0, component_type = 0;
        bool normalized = false;
    };

    View Access(int accessor, const std::string& ref_path) const {
        if (accessor < 0 || accessor >= int(model_.accessors.size()))
            Fail(ref_path, fmt::format("accessor index {} out of range", accessor));
        const tinygltf::Accessor& a = model_.accessors[std::size_t(accessor)];
        const std::string jp = fmt::format("/accessors/{}", accessor);
        if (a.sparse.isSparse) Fail(jp + "/sparse", "sparse accessors are not supported");
        View v;
        v.count = a.count;
        v.components = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
        v.component_type = a.componentType;
        v.normalized = a.normalized;
        const int csize = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
        if (v.components <= 0 || csize <= 0) Fail(jp, "unsupported accessor type");
        // An accessor without a buffer view holds zeros of any count: its count is what would
        // size the scene's arrays, so it is bounded before anything is allocated.
        if (a.count > kMaxAccessorCount)
            Fail(jp + "/count", fmt::format("{} elements is more than the {} an accessor may have",
                                            a.count, kMaxAccessorCount));
        if (a.bufferView < 0) return v;  // all zeros
        if (a.bufferView >= int(model_.bufferViews.size()))
            Fail(jp + "/bufferView", fmt::format("buffer view {} out of range", a.bufferView));
        const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(a.bufferView)];
        const int stride = a.ByteStride(bv);
        if (stride <= 0) Fail(jp, "invalid byte stride");
        if (bv.buffer < 0 || bv.buffer >= int(model_.buffers.size()))
            Fail(fmt::format("/bufferViews/{}/buffer", a.bufferView), "buffer out of range");
        const tinygltf::Buffer& buf = model_.buffers[std::size_t(bv.buffer)];
        const std::size_t elem = std::size_t(v.components) * std::size_t(csize);
        const std::size_t need =
            a.count == 0 ? 0 : a.byteOffset + (a.count - 1) * std::size_t(stride) + elem;
        if (need > bv.byteLength || bv.byteOffset + bv.byteLength > buf.data.size())
            Fail(jp, "accessor reaches past the end of its buffer");
        v.data = buf.data.data() + bv.byteOffset + a.byteOffset;
        v.stride = std::size_t(stride);
        return v;
    }

    static double Component(const View& v, std::size_t i, int k) {
        if (!v.data) return 0;
        const unsigned char* p = v.data + i * v.stride;
        auto get = [&](auto zero) {
            decltype(zero) x;
            std::memcpy(&x, p + std::size_t(k) * sizeof(x), sizeof(x));
            return x;
        };
        switch (v.component_type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT:
                return get(0.0f);
            case TINYGLTF_COMPONENT_TYPE_DOUBLE:
                return get(0.0);
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const double x = get(std::int8_t{});
                return v.normalized ? std::max(x / 127.0, -1.0) : x;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
                const double x = get(std::uint8_t{});
                return v.normalized ? x / 255.0 : x;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                const double x = get(std::int16_t{});
                return v.normalized ? std::max(x / 32767.0, -1.0) : x;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                const double x = get(std::uint16_t{});
                return v.normalized ? x / 65535.0 : x;
            }
            case TINYGLTF_COMPONENT_TYPE_INT:
                return get(std::int32_t{});
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
                return get(std::uint32_t{});
            default:
                return 0;
        }
    }

    void AddMesh(int mesh_index, const Mat4& world, const std::string& node_name) {
        const tinygltf::Mesh& mesh = model_.meshes[std::size_t(mesh_index)];
        const std::string name = !mesh.name.empty()   ? mesh.name
                                 : !node_name.empty() ? node_name
                                                      : fmt::format("mesh_{}", mesh_index);
        const bool flip = Det3(world) < 0;  // mirrored transforms reverse the winding
        for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = mesh.primitives[pi];
            const std::string jp = fmt::format("/meshes/{}/primitives/{}", mesh_index, pi);
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
                Warn(false,
                     fmt::format("{}: primitive mode {} is not TRIANGLES; skipped", jp, prim.mode));
                continue;
            }
            Warn(prim.targets.empty(), "morph targets are ignored (base geometry is used)");
            auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) {
                Warn(false, fmt::format("{}: primitive without POSITION; skipped", jp));
                continue;
            }
            const View pos = Access(pos_it->second, jp + "/attributes/POSITION");
            if (pos.components != 3)
                Fail(fmt::format("/accessors/{}", pos_it->second), "POSITION must be a VEC3");
            std::vector<Vec3> points(pos.count);
            for (std::size_t i = 0; i < pos.count; ++i) {
                const Vec3 p{Component(pos, i, 0), Component(pos, i, 1), Component(pos, i, 2)};
                if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                    Fail(fmt::format("/accessors/{}", pos_it->second),
                         fmt::format("non-finite position at element {}", i));
                points[i] = TransformPoint(world, p);
            }
            // NORMAL: shading normals (a VEC3 per position); non-finite ones are an error.
            std::vector<Vec3> normals;
            if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
                const std::string at = fmt::format("/accessors/{}", it->second);
                const View nrm = Access(it->second, jp + "/attributes/NORMAL");
                if (nrm.components != 3) Fail(at, "NORMAL must be a VEC3");
                if (nrm.count != pos.count)
                    Fail(at,
                         fmt::format("NORMAL has {} elements, POSITION {}", nrm.count, pos.count));
                normals.resize(nrm.count);
                for (std::size_t i = 0; i < nrm.count; ++i) {
                    const Vec3 n{Component(nrm, i, 0), Component(nrm, i, 1), Component(nrm, i, 2)};
                    if (!IsFinite(n)) Fail(at, fmt::format("non-finite normal at element {}", i));
                    normals[i] = TransformNormal(world, n);
                }
            }
            std::vector<std::size_t> indices;
            if (prim.indices >= 0) {
                const View idx = Access(prim.indices, jp + "/indices");
                if (idx.components != 1) Fail(jp + "/indices", "indices must be SCALAR");
                indices.resize(idx.count);
                for (std::size_t i = 0; i < idx.count; ++i) {
                    const double k = Component(idx, i, 0);
                    if (!(k >= 0) || !(k < double(points.size())) || k != std::floor(k))
                        Fail(jp + "/indices",
                             fmt::format("index {} at element {} is out of range (positions: {})",
                                         k, i, points.size()));
                    indices[i] = std::size_t(k);
                }
            } else {
                indices.resize(points.size());
                for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = i;
            }
            if (indices.size() % 3 != 0)
                Warn(false, fmt::format("{}: index count is not a multiple of 3; the remainder "
                                        "is ignored",
                                        jp));
            std::uint32_t material = 0;
            const Texture* texture = nullptr;
            View uv;
            if (prim.material >= 0) {
                if (prim.material >= int(material_index_.size()))
                    Fail(jp + "/material", fmt::format("material {} out of range", prim.material));
                material = material_index_[std::size_t(prim.material)];
                texture = TexCoords(std::size_t(prim.material), prim, jp, points.size(), uv);
            } else {
                material = DefaultMaterial();
            }
            Warn(prim.attributes.count("COLOR_0") == 0, "vertex colours (COLOR_0) are ignored");
            // Room for these triangles and for the back copies Finalize will add (of all
            // two-sided triangles so far), so the list is neither grown nor copied there.
            const std::size_t triangles = indices.size() / 3;
            if (scene_.materials[material].two_sided) two_sided_ += triangles;
            scene_.ReserveSurfaces(triangles + two_sided_);
            const SourceLocation origin{path_, 0, jp};
            tri_.resize(3);
            tri_normals_.resize(normals.empty() ? 0 : 3);
            bool bad_uv = false;
            for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
                tri_[0] = points[indices[t]];
                tri_[1] = points[indices[t + 1]];
                tri_[2] = points[indices[t + 2]];
                if (flip) std::swap(tri_[1], tri_[2]);
                if (!normals.empty()) {
                    for (std::size_t k = 0; k < 3; ++k) tri_normals_[k] = normals[indices[t + k]];
                    if (flip) std::swap(tri_normals_[1], tri_normals_[2]);
                }
                std::uint32_t m = material;
                if (texture) {
                    std::array<Vec2, 3> st;
                    bool finite = true;
                    for (std::size_t k = 0; k < 3; ++k) {
                        st[k] = {Component(uv, indices[t + k], 0),
                                 Component(uv, indices[t + k], 1)};
                        // Finite and within a million repeats (texel indices stay exact).
                        finite = finite && std::abs(st[k].x) < 1e6 && std::abs(st[k].y) < 1e6;
                    }
                    if (finite)
                        m = DerivedMaterial(
                            std::size_t(prim.material),
                            Tinted(std::size_t(prim.material), AverageOverTriangle(*texture, st)));
                    else
                        bad_uv = true;
                }
                scene_.AddPolygon(tri_, m, name, origin, tri_normals_);
            }
            Warn(!bad_uv, fmt::format("{}: non-finite or huge texture coordinates; those "
                                      "triangles use the base-colour factor",
                                      jp));
        }
    }

    std::array<double, 3> Tinted(std::size_t mi, std::array<double, 3> c) const {
        for (std::size_t k = 0; k < 3; ++k) c[k] *= infos_[mi].factor[int(k)];
        return c;
    }

    // For a primitive whose material has a base-colour texture: the texture and the view of
    // its TEXCOORD_n accessor; null (warned) when either is missing or unusable.
    const Texture* TexCoords(std::size_t mi, const tinygltf::Primitive& prim, const std::string& jp,
                             std::size_t vertices, View& uv) {
        const MaterialInfo& info = infos_[mi];
        if (info.texture < 0) return nullptr;
        const std::string attr = fmt::format("TEXCOORD_{}", info.texcoord);
        auto it = prim.attributes.find(attr);
        if (it == prim.attributes.end()) {
            Warn(false, fmt::format("{}: material '{}' has a base-colour texture but the primitive "
                                    "has no {}; base-colour factor used",
                                    jp, info.proto.name, attr));
            return nullptr;
        }
        const Texture* texture = textures_.Get(info.texture);
        if (!texture) return nullptr;
        uv = Access(it->second, jp + "/attributes/" + attr);
        if (uv.components != 2 || uv.count != vertices)
            Fail(fmt::format("/accessors/{}", it->second),
                 fmt::format("{} must be a VEC2 with one element per position", attr));
        return texture;
    }

    const std::string& path_;
    const tinygltf::Model& model_;
    Scene& scene_;
    TextureCache textures_;
    std::vector<std::uint32_t> material_index_;
    std::vector<MaterialInfo> infos_;
    std::unordered_set<std::string> material_names_;
    std::vector<Vec3> tri_, tri_normals_;
    std::size_t two_sided_ = 0;  // triangles with two-sided materials so far
    std::optional<std::uint32_t> default_material_;
    std::set<int> on_path_;
    std::set<std::string> warned_;
    bool camera_taken_ = false;
};

bool IsBinaryGltf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError({path, 0, {}}, "cannot open file");
    char magic[4] = {};
    in.read(magic, 4);
    return in.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
}

}  // namespace
}  // namespace wavelux::gltf

namespace wavelux {

void LoadGltfInto(const std::string& path, Scene& scene) {
    const bool binary = gltf::IsBinaryGltf(path);
    tinygltf::TinyGLTF parser;
    gltf::ImageBytes images;
    parser.SetImageLoader(&gltf::KeepImageBytes, &images);
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = binary ? parser.LoadBinaryFromFile(&model, &err, &warn, path)
                           : parser.LoadASCIIFromFile(&model, &err, &warn, path);
    auto trim = [](std::string s) {
        while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
        return s;
    };
    if (!ok) {
        throw SceneError({path, 0, {}}, fmt::format("cannot load glTF: {}",
                                                    err.empty() ? "unknown error" : trim(err)));
    }
    if (!warn.empty()) scene.warnings.push_back(fmt::format("{}: {}", path, trim(warn)));
    gltf::GltfReader(path, model, images, scene).Run();
}

}  // namespace wavelux
