// libFuzzer harness: the JSON scene loader on arbitrary bytes (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".json", [](const wavelux::Scene& scene) {
        // A JSON scene is polygons or, with "flatland", segments only (CheckLoadedScene); its
        // polygons are triangles and quads.
        wavelux::fuzz::Assert(scene.flatland || wavelux::fuzz::AllPolygons(scene),
                               "JSON polygons are triangles and quads");
    });
}
