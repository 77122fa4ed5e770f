// libFuzzer harness: the glTF loader on arbitrary bytes as .gltf text (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".gltf", [](const wavelux::Scene& scene) {
        // glTF primitives are triangle lists, and every surface names its primitive's JSON path.
        wavelux::fuzz::Assert(wavelux::fuzz::AllPolygons(scene, true), "glTF gives triangles");
        for (const wavelux::Surface& s : scene.surfaces)
            wavelux::fuzz::Assert(s.origin.json_path.find("/meshes/") == 0,
                                   "glTF surfaces name their primitive");
    });
}
