#include "render/final_gather.h"

#include <atomic>
#include <cmath>

#include "render/camera_rays.h"
#include "render/display.h"
#include "render/pixel_loop.h"
#include "render/point_gather.h"
#include "scene/scene.h"
#include "system/radiosity_system.h"
#include "util/interrupter.h"
#include "util/rng.h"
#include "util/stats.h"

namespace wavelux {
namespace {

StatCounter g_gather_rays("Gather/shadow rays");
StatCounter g_gather_links("Gather/strong link evaluations");

}  // namespace

const char* ToString(GatherSources sources) {
    return sources == GatherSources::All ? "all" : "emitters";
}

FinalGatherImages RenderFinalGather(const RadiositySystem& system, const Visibility& visibility,
                                    const Camera& camera, const FinalGatherSettings& settings,
                                    Interrupter* interrupter) {
    const PointGather gather(system, visibility, settings);
    const Scene& scene = system.scene();
    const CameraRays rays(camera);
    const int grid = std::max(1, int(std::ceil(std::sqrt(double(std::max(1, settings.spp))))));
    const PixelStrata strata(grid * grid);
    const int spp = strata.size();

    FinalGatherImages out;
    out.image = Image(camera.width, camera.height);
    out.samples = Image(camera.width, camera.height);
    std::atomic<std::uint64_t> ray_total{0}, link_total{0};
    ForEachPixel<GatherCounts>(
        camera.width, camera.height, settings.seed, 0x67617468ULL, "Gather", interrupter,
        [&](int x, int y, Rng& rng, GatherCounts& counts) {
            Rgb sum, sum2;
            GatherCounts pixel;
            strata.ForEach(rng, [&](int, const Vec2& offset) {
                std::uint32_t s = 0;
                Vec3 p;
                Rgb radiance;
                const Vec3 view = rays.Direction(x + offset.x, y + offset.y);
                if (ResolveVisibleSurface(scene, visibility, rays.Origin(view), view, &s, &p))
                    radiance = gather.Shade(s, p, -Normalize(view), rng, pixel);
                sum += radiance;
                sum2 += radiance * radiance;
            });
            counts.rays += pixel.rays;
            counts.links += pixel.links;
            const Rgb mean = sum / float(spp);
            out.image.at(x, y) = mean;
            // Standard error of the pixel mean from the spread of its samples.
            const Rgb var = sum2 / float(spp) - mean * mean;
            const float se =
                spp > 1 ? std::sqrt(std::max(0.0f, var.Average()) / float(spp - 1)) : 0.0f;
            out.samples.at(x, y) = Rgb(se, float(pixel.links) / float(spp), float(pixel.rays));
        },
        [&](GatherCounts& counts) {
            ray_total += counts.rays;
            link_total += counts.links;
        });
    out.shadow_rays = ray_total.load();
    out.strong_evaluations = link_total.load();
    g_gather_rays += std::int64_t(out.shadow_rays);
    g_gather_links += std::int64_t(out.strong_evaluations);
    return out;
}

}  // namespace wavelux
