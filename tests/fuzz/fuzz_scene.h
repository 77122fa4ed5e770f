#pragma once
// The body of every scene-loader fuzz harness: the input is written to a file with the
// format's extension (the loaders read files, includes and textures by path) and loaded. Bad
// input may only ever raise the library's own errors (SceneError, IoError, SettingsError);
// anything else — another exception, a crash, a sanitizer report, a leak, a timeout or an
// allocation past libFuzzer's limit — is a failure, and so is a scene that loads but breaks
// the contract of Scene (CheckLoadedScene()).

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "scene/loader.h"
#include "util/error.h"
#include "util/log.h"
#include "util/utf8.h"

namespace wavelux::fuzz {

// A directory of this process's own (removed at exit is not needed: one file, rewritten).
inline const std::string& WorkDirectory() {
    static const std::string dir = [] {
        char name[] = "/tmp/wavelux_fuzz.XXXXXX";
        const char* made = mkdtemp(name);
        if (!made) std::abort();
        return std::string(made);
    }();
    return dir;
}

// Aborts, naming the broken rule, unless `scene` keeps what every loader promises (a scene
// without surfaces is refused later, by the commands that solve or render): every surface with a
// material index in range, a finite positive area, a finite unit normal and a twin that links back;
// materials with diffuse reflectance in [0, 1), finite non-negative emission; names that are valid
// UTF-8.
// Aborts, naming `rule`, unless it holds: the harnesses' assertion.
inline void Assert(bool holds, const char* rule) {
    if (holds) return;
    std::fprintf(stderr, "loaded scene breaks its contract: %s\n", rule);
    std::abort();
}

inline void CheckLoadedScene(const Scene& scene) {
    auto fail = [](const char* rule) { Assert(false, rule); };
    for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
        const Surface& s = scene.surfaces[i];
        if (s.material >= scene.materials.size()) fail("material index in range");
        if (!(s.area > 0) || !std::isfinite(s.area)) fail("finite positive area");
        const double n = Length(s.normal);
        if (!std::isfinite(n) || std::abs(n - 1) > 1e-6) fail("unit normal");
        if (s.twin >= 0 && (std::size_t(s.twin) >= scene.surfaces.size() ||
                            scene.surfaces[std::size_t(s.twin)].twin != std::int32_t(i)))
            fail("twins link back");
        const std::string name = s.name.str();
        if (ValidUtf8(name) != name) fail("names are UTF-8");
        if ((s.shape.count == 2) != scene.flatland) fail("segments exactly in flatland scenes");
    }
    for (const Material& m : scene.materials) {
        for (int c = 0; c < 3; ++c) {
            if (!(m.diffuse[c] >= 0 && m.diffuse[c] < 1)) fail("diffuse reflectance in [0, 1)");
            if (!(m.emission[c] >= 0) || !std::isfinite(m.emission[c]))
                fail("finite non-negative emission");
        }
        if (ValidUtf8(m.name) != m.name) fail("material names are UTF-8");
    }
}

// The surface cap of fuzzed loads: well above the seed corpus's scenes, low enough that an input
// expanding to millions of polygons (nested MGF arrays) ends in the loader's limit error within
// the fuzzer's timeout instead of spending it on tessellation.
inline constexpr std::size_t kFuzzMaxSurfaces = 100'000;

// Loads the input as a file with `extension` under the fuzzing cap; a scene that loads must
// keep CheckLoadedScene(), stay within the cap (with back copies) and pass `check`, the
// format's own contract.
template <typename Check>
int LoadInput(const std::uint8_t* data, std::size_t size, const char* extension, Check&& check) {
    static const bool quiet = [] {
        Log::SetLevel(LogLevel::Off);
        return true;
    }();
    (void)quiet;
    const std::string path = WorkDirectory() + "/input" + extension;
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const Scene scene = LoadScene(path, SceneLimits{kFuzzMaxSurfaces});
        CheckLoadedScene(scene);
        Assert(scene.surfaces.size() <= 2 * kFuzzMaxSurfaces, "the surface cap holds");
        check(scene);
    } catch (const SceneError&) {
    } catch (const IoError&) {
    } catch (const SettingsError&) {
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception from the loader: %s\n", e.what());
        std::abort();
    }
    return 0;
}

// True when every surface is a polygon of 3 or 4 vertices (no flatland segment) and, with
// `triangles_only`, a triangle.
inline bool AllPolygons(const Scene& scene, bool triangles_only = false) {
    for (const Surface& s : scene.surfaces)
        if (s.shape.count != 3 && (triangles_only || s.shape.count != 4)) return false;
    return !scene.flatland;
}

}  // namespace wavelux::fuzz
