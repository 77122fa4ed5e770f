#pragma once
// Writes a loaded scene as OBJ + MTL (tessellated: quads and triangles as they are in the
// scene). Both files are written atomically; the MTL sits beside the OBJ with the same stem.

#include <string>

namespace wavelux {

struct Scene;

struct ObjWriteStats {
    std::size_t vertices = 0, faces = 0, materials = 0;
    std::size_t smooth_faces = 0;  // faces written with shading normals (vn)
    std::string mtl_path;
};

// Two-sided surfaces are written once (their back copies are implied); MTL cannot say
// "two-sided" or hold Ward/GGX lobes, so those are written as comments. Emission → Ke,
// diffuse → Kd, Phong → Ks/Ns, so LoadScene reads the diffuse scene back unchanged; shading
// normals are written as `vn`, so it reads them back too.
ObjWriteStats WriteObj(const Scene& scene, const std::string& obj_path);

}  // namespace wavelux
