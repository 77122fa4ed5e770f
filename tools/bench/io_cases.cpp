// `wavelux bench --suite io`: scene loading. The example MGF scenes are loaded when they are in
// the shared directory (WAVELUX_SHARED_DIR, else ../shared), and generated files of 10^6 faces
// (MGF, plain and textured glTF) are written once to the temporary directory and loaded. Each
// case reports load time, faces per second and the load's peak memory.

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench_case.h"
#include "bench/scene_generators.h"
#include "peak_rss.h"
#include "scene/loader.h"
#include "util/timer.h"

namespace wavelux::tools {

std::vector<BenchCase> IoCases() {
    std::vector<BenchCase> cases;
    // faces: input polygons (front surfaces; two-sided materials add a back copy each).
    auto load_case = [](const std::string& name, const std::string& path) {
        return BenchCase{name, [path]() {
                             ResetPeakRss();
                             const std::uint64_t rss_before = CurrentRssBytes();
                             Timer t;
                             const Scene scene = LoadScene(path);
                             const double seconds = t.Seconds();
                             const std::uint64_t peak = PeakRssBytes();
                             const SceneStats st = scene.Stats();
                             const std::size_t faces = st.surfaces - st.two_sided;
                             return nlohmann::json{
                                 {"file", path},
                                 {"surfaces", st.surfaces},
                                 {"faces", faces},
                                 {"materials", st.materials},
                                 {"load_seconds", seconds},
                                 {"faces_per_second", double(faces) / seconds},
                                 {"load_peak_rss_mb", double(peak) / 1e6},
                                 {"load_rss_growth_mb", (double(peak) - double(rss_before)) / 1e6}};
                         }};
    };
    const char* env = std::getenv("WAVELUX_SHARED_DIR");
    const std::filesystem::path shared = env && *env
                                             ? std::filesystem::path(env)
                                             : std::filesystem::current_path() / ".." / "shared";
    for (const char* f : {"cube.mgf", "office3/office.mgf", "hospital/hosp.mgf", "soda.mgf"}) {
        const std::filesystem::path p = shared / "scenes" / "mgf" / f;
        if (std::filesystem::exists(p))
            cases.push_back(load_case(std::string("mgf-") + f, p.string()));
    }
    // Generated 10^6-face files, written once to the temporary directory.
    const std::filesystem::path tmp = std::filesystem::temp_directory_path();
    auto generated = [&](const std::string& name, const std::string& file,
                         std::function<void(const std::string&)> write) {
        const std::string path = (tmp / file).string();
        cases.push_back({name, [path, write, load_case]() {
                             if (!std::filesystem::exists(path)) write(path);
                             return load_case("", path).run();
                         }});
    };
    generated("mgf-generated-1M-faces", "wavelux_bench_1M.mgf",
              [](const std::string& p) { WriteGridMgf(p, 1000000); });
    generated("gltf-generated-1M-faces", "wavelux_bench_1M.glb",
              [](const std::string& p) { WriteGridGlb(p, 1000000); });
    generated("gltf-generated-1M-faces-textured", "wavelux_bench_1M_textured.glb",
              [](const std::string& p) { WriteGridGlb(p, 1000000, 256); });
    return cases;
}

}  // namespace wavelux::tools
