// libFuzzer harness: the OBJ + MTL loader on arbitrary bytes (tests/fuzz/fuzz_scene.h).

#include "fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return wavelux::fuzz::LoadInput(data, size, ".obj");
}
