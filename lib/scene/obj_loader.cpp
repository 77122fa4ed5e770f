// OBJ + MTL loading through tinyobjloader. tinyobjloader is lenient (it accepts NaN vertices,
// silently drops missing material files, and keeps no line numbers), so a short validation
// pass reads the files first and reports located errors; tinyobjloader then does the parsing.

#include <tiny_obj_loader.h>

#include <fmt/format.h>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "scene/loader.h"

namespace wavelux {
namespace {

namespace fs = std::filesystem;

struct ObjPrescan {
    std::vector<int> face_lines;                // line of every face, in file order
    std::map<std::string, int> material_lines;  // newmtl name -> line in its MTL file
    std::map<std::string, std::string> material_files;
    std::vector<std::pair<std::string, int>> usemtl;  // (name, line)
};

std::ifstream OpenOrThrow(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw SceneError({path, 0, {}}, "cannot open file");
    return in;
}

// Reads whitespace-separated tokens after the keyword.
std::vector<std::string> Tokens(const std::string& line) {
    std::istringstream is(line);
    std::vector<std::string> t;
    std::string s;
    while (is >> s) t.push_back(s);
    return t;
}

double ParseNumber(const std::string& tok, const SourceLocation& at, const char* what) {
    const char* b = tok.c_str();
    char* e = nullptr;
    errno = 0;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0') throw SceneError(at, fmt::format("malformed {} '{}'", what, tok));
    if (!std::isfinite(v)) throw SceneError(at, fmt::format("non-finite {} '{}'", what, tok));
    return v;
}

void PrescanMtl(const std::string& path, ObjPrescan& pre) {
    std::ifstream in = OpenOrThrow(path);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const auto t = Tokens(line);
        if (t.empty() || t[0][0] == '#') continue;
        const SourceLocation at{path, number, {}};
        if (t[0] == "newmtl") {
            if (t.size() < 2) throw SceneError(at, "newmtl without a name");
            pre.material_lines[t[1]] = number;
            pre.material_files[t[1]] = path;
        } else if (t[0] == "Kd" || t[0] == "Ke" || t[0] == "Ks" || t[0] == "Ns" || t[0] == "Pr" ||
                   t[0] == "Pm") {
            if ((t[0] == "Pr" || t[0] == "Pm") && t.size() >= 2) {
                const double v = ParseNumber(t[1], at, t[0].c_str());
                if (v < 0 || v > 1)
                    throw SceneError(at, fmt::format("{} must be in [0, 1] (got {})", t[0], v));
            }
            if (t.size() < 2) throw SceneError(at, fmt::format("{} needs a value", t[0]));
            for (std::size_t i = 1; i < t.size(); ++i) ParseNumber(t[i], at, t[0].c_str());
        }
    }
}

ObjPrescan PrescanObj(const std::string& path) {
    ObjPrescan pre;
    std::ifstream in = OpenOrThrow(path);
    const fs::path dir = fs::path(path).parent_path();
    std::string line;
    int number = 0;
    long vertices = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty()) continue;
        const auto t = Tokens(line);
        if (t.empty() || t[0][0] == '#') continue;
        const SourceLocation at{path, number, {}};
        if (t[0] == "v") {
            if (t.size() < 4) throw SceneError(at, "vertex needs three coordinates");
            for (int i = 1; i <= 3; ++i) ParseNumber(t[i], at, "vertex coordinate");
            ++vertices;
        } else if (t[0] == "f") {
            if (t.size() < 4) throw SceneError(at, "face needs at least three vertices");
            for (std::size_t i = 1; i < t.size(); ++i) {
                const std::string idx = t[i].substr(0, t[i].find('/'));
                char* e = nullptr;
                const long k = std::strtol(idx.c_str(), &e, 10);
                if (idx.empty() || *e != '\0') {
                    throw SceneError(at, fmt::format("malformed face vertex '{}'", t[i]));
                }
                const long resolved = k < 0 ? vertices + 1 + k : k;
                if (k == 0 || resolved < 1 || resolved > vertices) {
                    throw SceneError(
                        at, fmt::format("vertex index {} out of range (1..{})", k, vertices));
                }
            }
            pre.face_lines.push_back(number);
        } else if (t[0] == "mtllib") {
            if (t.size() < 2) throw SceneError(at, "mtllib without a file name");
            for (std::size_t i = 1; i < t.size(); ++i) {
                const fs::path mtl = dir / t[i];
                if (!fs::exists(mtl)) {
                    throw SceneError(at, fmt::format("missing MTL file '{}'", mtl.string()));
                }
                PrescanMtl(mtl.string(), pre);
            }
        } else if (t[0] == "usemtl") {
            if (t.size() < 2) throw SceneError(at, "usemtl without a name");
            pre.usemtl.emplace_back(t[1], number);
            if (!pre.material_lines.count(t[1])) {
                throw SceneError(at,
                                 fmt::format("material '{}' is not defined in any MTL file", t[1]));
            }
        }
    }
    return pre;
}

Rgb ToRgb(const tinyobj::real_t* c) {
    return {float(c[0]), float(c[1]), float(c[2])};
}

}  // namespace

void LoadObjInto(const std::string& path, Scene& scene) {
    const ObjPrescan pre = PrescanObj(path);

    tinyobj::ObjReaderConfig config;
    config.triangulate = false;
    config.vertex_color = false;
    config.mtl_search_path = fs::path(path).parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        throw SceneError({path, 0, {}}, "cannot parse OBJ: " + reader.Error());
    }
    const auto& attrib = reader.GetAttrib();
    const auto& shapes = reader.GetShapes();
    const auto& mats = reader.GetMaterials();

    // Materials of this file, mapped to scene material indices.
    std::vector<std::uint32_t> material_index(mats.size());
    for (std::size_t i = 0; i < mats.size(); ++i) {
        const tinyobj::material_t& src = mats[i];
        Material m;
        m.name = src.name;
        m.diffuse = ToRgb(src.diffuse);
        m.emission = ToRgb(src.emission);
        const Rgb ks = ToRgb(src.specular);
        if (!ks.IsBlack()) m.phong = PhongLobe{ks, float(src.shininess)};
        // PBR extension (Pm metallic, Pr roughness), mapped as glTF's metallic-roughness:
        // diffuse Kd·(1 − Pm), GGX conductor with R = Kd·Pm and α = Pr² (at least 1e-3).
        if (src.metallic > 0) {
            const float metallic = float(src.metallic);
            GgxLobe g;
            g.reflectance = m.diffuse * metallic;
            g.roughness = std::max(1e-3f, float(src.roughness * src.roughness));
            m.diffuse = m.diffuse * (1.0f - metallic);
            m.ggx = g;
            m.phong.reset();
        }
        auto it = pre.material_lines.find(src.name);
        m.origin = {it != pre.material_lines.end() ? pre.material_files.at(src.name) : path,
                    it != pre.material_lines.end() ? it->second : 0,
                    {}};
        ValidateMaterial(m);
        material_index[i] = scene.AddMaterial(std::move(m));
    }
    std::uint32_t default_material = 0;
    bool have_default = false;
    auto get_default = [&]() {
        if (!have_default) {
            Material m;
            m.name = "default";
            m.diffuse = Rgb(0.5f);
            m.origin = {path, 0, {}};
            if (scene.FindMaterial("default") < 0) {
                scene.warnings.push_back(
                    fmt::format("{}: faces without a material use 'default' (diffuse 0.5)", path));
            }
            default_material = scene.AddMaterial(std::move(m));
            have_default = true;
        }
        return default_material;
    };

    std::size_t face_counter = 0;
    std::vector<Vec3> poly, normals;
    for (const tinyobj::shape_t& shape : shapes) {
        const auto& mesh = shape.mesh;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++face_counter) {
            const int nv = mesh.num_face_vertices[f];
            const int line =
                face_counter < pre.face_lines.size() ? pre.face_lines[face_counter] : 0;
            poly.clear();
            normals.clear();
            bool all_normals = true;  // `vn` shading normals on every vertex of the face
            for (int k = 0; k < nv; ++k) {
                // The pre-scan checks the indices it reads; the parser's own reading of a
                // malformed line may still differ, so every index is checked where it is used.
                const std::size_t at = offset + std::size_t(k);
                const int vi = at < mesh.indices.size() ? mesh.indices[at].vertex_index : -1;
                if (vi < 0 || 3 * std::size_t(vi) + 2 >= attrib.vertices.size())
                    throw SceneError({path, line, {}},
                                     fmt::format("vertex index {} out of range ({} vertices)",
                                                 vi + 1, attrib.vertices.size() / 3));
                poly.push_back({attrib.vertices[3 * std::size_t(vi)],
                                attrib.vertices[3 * std::size_t(vi) + 1],
                                attrib.vertices[3 * std::size_t(vi) + 2]});
                const int ni = mesh.indices[at].normal_index;
                if (ni >= 0 && 3 * std::size_t(ni) + 2 < attrib.normals.size())
                    normals.push_back({attrib.normals[3 * std::size_t(ni)],
                                       attrib.normals[3 * std::size_t(ni) + 1],
                                       attrib.normals[3 * std::size_t(ni) + 2]});
                else
                    all_normals = false;
            }
            if (!all_normals) normals.clear();
            offset += std::size_t(nv);
            const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
            const std::uint32_t material = mid >= 0 && std::size_t(mid) < material_index.size()
                                               ? material_index[mid]
                                               : get_default();
            const std::string name = shape.name.empty() ? "default" : shape.name;
            scene.AddPolygon(poly, material, name, {path, line, {}}, normals);
        }
    }
}

}  // namespace wavelux
