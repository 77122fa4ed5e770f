// libFuzzer harness: the MGF loader on arbitrary bytes (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".mgf", [](const wavelux::Scene& scene) {
        // MGF faces and primitives become triangles and quads; MGF has no camera entity.
        wavelux::fuzz::Assert(wavelux::fuzz::AllPolygons(scene), "MGF gives triangles and quads");
        wavelux::fuzz::Assert(!scene.has_camera, "MGF has no camera");
    });
}
