#include "scene/obj_writer.h"

#include <fmt/format.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "scene/scene.h"

namespace wavelux {
namespace {
// MTL and OBJ names cannot contain whitespace.
std::string SafeName(const std::string& name) {
    std::string out = name.empty() ? std::string("unnamed") : name;
    for (char& c : out)
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') c = '_';
    return out;
}
}  // namespace

ObjWriteStats WriteObj(const Scene& scene, const std::string& obj_path) {
    namespace fs = std::filesystem;
    ObjWriteStats stats;
    fs::path mtl = obj_path;
    mtl.replace_extension(".mtl");
    stats.mtl_path = mtl.string();

    std::string m = fmt::format("# wavelux material library for {}\n", scene.source);
    for (const Material& mat : scene.materials) {
        m += fmt::format("\nnewmtl {}\nKd {:.9g} {:.9g} {:.9g}\n", SafeName(mat.name),
                         mat.diffuse.r, mat.diffuse.g, mat.diffuse.b);
        if (mat.IsEmitter())
            m += fmt::format("Ke {:.9g} {:.9g} {:.9g}\n", mat.emission.r, mat.emission.g,
                             mat.emission.b);
        if (mat.phong)
            m += fmt::format("Ks {:.9g} {:.9g} {:.9g}\nNs {:.9g}\n", mat.phong->specular.r,
                             mat.phong->specular.g, mat.phong->specular.b, mat.phong->exponent);
        if (mat.two_sided) m += "# two_sided (not expressible in MTL)\n";
        if (mat.ward)
            m += fmt::format(
                "# ward specular {} {} {} alpha_x {} alpha_y {} (not expressible in MTL)\n",
                mat.ward->specular.r, mat.ward->specular.g, mat.ward->specular.b, mat.ward->alpha_x,
                mat.ward->alpha_y);
        if (mat.ggx)
            m += fmt::format("# ggx reflectance {} {} {} roughness {} (not expressible in MTL)\n",
                             mat.ggx->reflectance.r, mat.ggx->reflectance.g, mat.ggx->reflectance.b,
                             mat.ggx->roughness);
        if (mat.constant_albedo)
            m += fmt::format("# constant_albedo reflectance {} {} {} (not expressible in MTL)\n",
                             mat.constant_albedo->reflectance.r, mat.constant_albedo->reflectance.g,
                             mat.constant_albedo->reflectance.b);
        ++stats.materials;
    }

    std::string o =
        fmt::format("# wavelux export of {}\nmtllib {}\n", scene.source, mtl.filename().string());
    std::string current_name, current_material;
    for (const Surface& s : scene.surfaces) {
        if (s.back_side) continue;
        const std::string name = SafeName(s.name);
        const std::string material = SafeName(scene.materials[s.material].name);
        if (name != current_name) {
            o += fmt::format("o {}\n", name);
            current_name = name;
            current_material.clear();
        }
        if (material != current_material) {
            o += fmt::format("usemtl {}\n", material);
            current_material = material;
        }
        for (int k = 0; k < s.shape.count; ++k)
            o += fmt::format("v {:.9g} {:.9g} {:.9g}\n", s.shape.v[k].x, s.shape.v[k].y,
                             s.shape.v[k].z);
        // Shading normals as `vn`, one per vertex, in the face's own order.
        const bool smooth = s.shading_normals >= 0;
        if (smooth) {
            const VertexNormals& n = scene.shading_normals[std::size_t(s.shading_normals)];
            for (int k = 0; k < s.shape.count; ++k)
                o += fmt::format("vn {:.9g} {:.9g} {:.9g}\n", n.n[k].x, n.n[k].y, n.n[k].z);
            ++stats.smooth_faces;
        }
        o += "f";
        for (int k = 0; k < s.shape.count; ++k) {
            const long index = long(k) - long(s.shape.count);  // relative indices
            o += smooth ? fmt::format(" {}//{}", index, index) : fmt::format(" {}", index);
        }
        o += "\n";
        stats.vertices += std::size_t(s.shape.count);
        ++stats.faces;
    }
    WriteFileAtomic(stats.mtl_path, m);
    WriteFileAtomic(obj_path, o);
    return stats;
}

}  // namespace wavelux
