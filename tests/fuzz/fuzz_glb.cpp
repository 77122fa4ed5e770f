// libFuzzer harness: the glTF loader on arbitrary bytes as a binary GLB container
// (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".glb", [](const wavelux::Scene& scene) {
        // GLB holds a glTF document: triangle lists, each surface naming its primitive.
        wavelux::fuzz::Assert(wavelux::fuzz::AllPolygons(scene, true), "GLB gives triangles");
        for (const wavelux::Surface& s : scene.surfaces)
            wavelux::fuzz::Assert(s.origin.json_path.find("/meshes/") == 0,
                                   "GLB surfaces name their primitive");
    });
}
