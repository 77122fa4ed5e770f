// libFuzzer harness: the JSON loader on flatland scenes (segments) on arbitrary bytes
// (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".json", [](const wavelux::Scene& scene) {
        // Flatland segments lie in the z = 0 plane.
        if (!scene.flatland) return;
        for (const wavelux::Surface& s : scene.surfaces)
            wavelux::fuzz::Assert(s.shape.v[0].z == 0 && s.shape.v[1].z == 0,
                                   "flatland segments lie in z = 0");
    });
}
