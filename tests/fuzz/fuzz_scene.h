#pragma once
// The body of every scene-loader fuzz harness: the input is written to a file with the
// format's extension (the loaders read files, includes and textures by path) and loaded. Bad
// input may only ever raise the library's own errors (SceneError, IoError, SettingsError);
// anything else — another exception, a crash, a sanitizer report, a leak, a timeout or an
// allocation past libFuzzer's limit — is a failure.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "scene/loader.h"
#include "util/error.h"
#include "util/log.h"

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

inline int LoadInput(const std::uint8_t* data, std::size_t size, const char* extension) {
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
        const Scene scene = LoadScene(path);
        (void)scene;
    } catch (const SceneError&) {
    } catch (const IoError&) {
    } catch (const SettingsError&) {
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception from the loader: %s\n", e.what());
        std::abort();
    }
    return 0;
}

}  // namespace wavelux::fuzz
