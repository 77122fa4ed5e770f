// `wavelux bench --suite visibility`: occlusion rays per second of the BVH (visibility/) on the
// Cornell box and on 100k random triangles in a closed room, on one thread and on all. The
// segments join random points inside the scene bounds and are made before the timer starts, so
// only tracing is timed.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "bench/bench_case.h"
#include "bench/scene_generators.h"
#include "scene/loader.h"
#include "util/parallel.h"
#include "util/rng.h"
#include "util/timer.h"
#include "visibility/visibility.h"

namespace wavelux::tools {
namespace {

nlohmann::json OcclusionThroughput(const Scene& scene, int threads, std::size_t rays) {
    const ThreadLimit limit(threads);
    const Visibility vis(scene);
    const Bounds3 b = scene.Bounds();
    const Vec3 lo = b.lo + b.Diagonal() * 0.01, d = b.Diagonal() * 0.98;
    std::vector<Segment> segments(rays);
    Rng rng(7);
    for (Segment& s : segments) {
        s.a = Vec3f(lo + Vec3{d.x * rng.Uniform(), d.y * rng.Uniform(), d.z * rng.Uniform()});
        s.b = Vec3f(lo + Vec3{d.x * rng.Uniform(), d.y * rng.Uniform(), d.z * rng.Uniform()});
    }
    std::vector<std::uint8_t> visible(rays);
    Timer t;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays, 4096), [&](const auto& r) {
        vis.VisibleBatch({segments.data() + r.begin(), r.size()},
                         {visible.data() + r.begin(), r.size()});
    });
    const double seconds = t.Seconds();
    std::size_t unblocked = 0;
    for (std::uint8_t v : visible) unblocked += v;
    const int used = threads > 0 ? threads : ThreadLimit::HardwareThreads();
    return {{"rays", rays},
            {"threads", used},
            {"trace_seconds", seconds},
            {"rays_per_second", double(rays) / seconds},
            {"rays_per_second_per_thread", double(rays) / seconds / used},
            {"unblocked_fraction", double(unblocked) / double(rays)},
            {"primitives", scene.surfaces.size()},
            {"bvh_seconds", vis.build_seconds()}};
}

}  // namespace

std::vector<BenchCase> VisibilityCases() {
    auto cornell = std::make_shared<Scene>(BuiltinCornellBox());
    auto random = std::make_shared<Scene>(RandomTrianglesScene(100000, 1));
    constexpr std::size_t kRays = 2'000'000;
    return {
        {"cornell-1thread", [cornell] { return OcclusionThroughput(*cornell, 1, kRays); }},
        {"cornell-all-threads", [cornell] { return OcclusionThroughput(*cornell, 0, kRays); }},
        {"random100k-1thread", [random] { return OcclusionThroughput(*random, 1, kRays); }},
        {"random100k-all-threads", [random] { return OcclusionThroughput(*random, 0, kRays); }},
    };
}

}  // namespace wavelux::tools
