#include "render/mesh_export.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "io/atomic_file.h"
#include "io/srgb.h"
#include "render/solution_field.h"
#include "system/radiosity_system.h"

namespace wavelux {
namespace {
struct PlyVertex {
    float x, y, z;
    float r, g, b;
    std::uint8_t cr, cg, cb;
};

}  // namespace

std::size_t ExportRadianceMesh(const RadiositySystem& system, const std::string& path,
                               double exposure_stops) {
    const Hierarchy& h = system.hierarchy();
    const SolutionField field(system);
    const float scale = float(std::pow(2.0, exposure_stops) / std::numbers::pi);
    std::vector<PlyVertex> vertices;
    std::vector<std::uint32_t> faces;  // count followed by indices
    std::size_t face_count = 0;
    for (std::uint32_t s = 0; s < h.surface_count(); ++s) {
        std::vector<NodeId> stack{s};
        while (!stack.empty()) {
            const NodeId n = stack.back();
            stack.pop_back();
            if (!h.node(n).IsLeaf()) {
                for (NodeId c : h.Children(n)) stack.push_back(c);
                continue;
            }
            const ElementShape& shape = h.shape(n);
            double u[4], v[4];
            h.CornerParameters(n, u, v);
            faces.push_back(shape.count);
            for (int k = 0; k < shape.count; ++k) {
                const Rgb radiance =
                    field.RadiosityAt(s, u[k], v[k]) * float(1.0 / std::numbers::pi);
                PlyVertex pv{shape.v[k].x,
                             shape.v[k].y,
                             shape.v[k].z,
                             radiance.r,
                             radiance.g,
                             radiance.b,
                             LinearToSrgb8(radiance.r * scale * float(std::numbers::pi)),
                             LinearToSrgb8(radiance.g * scale * float(std::numbers::pi)),
                             LinearToSrgb8(radiance.b * scale * float(std::numbers::pi))};
                faces.push_back(std::uint32_t(vertices.size()));
                vertices.push_back(pv);
            }
            ++face_count;
        }
    }
    std::string out = fmt::format(
        "ply\nformat binary_little_endian 1.0\ncomment wavelux radiance mesh (linear radiance "
        "in radiance_*; sRGB preview in red/green/blue)\nelement vertex {}\nproperty float x\n"
        "property float y\nproperty float z\nproperty float radiance_r\nproperty float "
        "radiance_g\nproperty float radiance_b\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nelement face {}\nproperty list uchar uint vertex_indices\n"
        "end_header\n",
        vertices.size(), face_count);
    for (const PlyVertex& pv : vertices) {
        char buf[27];
        std::memcpy(buf, &pv.x, 24);
        buf[24] = char(pv.cr);
        buf[25] = char(pv.cg);
        buf[26] = char(pv.cb);
        out.append(buf, 27);
    }
    for (std::size_t i = 0; i < faces.size();) {
        const std::uint32_t count = faces[i++];
        out.push_back(char(count));
        out.append(reinterpret_cast<const char*>(&faces[i]), count * sizeof(std::uint32_t));
        i += count;
    }
    WriteFileAtomic(path, out);
    return face_count;
}

}  // namespace wavelux
