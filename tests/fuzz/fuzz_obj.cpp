// libFuzzer harness: the OBJ + MTL loader on arbitrary bytes (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".obj", [](const wavelux::Scene& scene) {
        // OBJ faces become triangles and quads, and the file has no camera of its own.
        wavelux::fuzz::Assert(wavelux::fuzz::AllPolygons(scene), "OBJ gives triangles and quads");
        wavelux::fuzz::Assert(!scene.has_camera, "OBJ has no camera");
    });
}
