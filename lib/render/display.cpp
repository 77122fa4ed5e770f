#include "render/display.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>

#include "render/camera_rays.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "util/interrupter.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {

bool ResolveVisibleSurface(const Scene& scene, const Visibility& visibility, const Vec3& origin,
                           const Vec3& dir, std::uint32_t* surface, Vec3* point) {
    const RayHit hit = visibility.Intersect(origin, dir);
    if (!hit.hit) return false;
    std::uint32_t s = hit.surface;
    if (Dot(scene.surfaces[s].normal, dir) > 0) {
        if (scene.surfaces[s].twin < 0) return false;
        s = std::uint32_t(scene.surfaces[s].twin);
    }
    *surface = s;
    *point = hit.point;
    return true;
}

Image RenderDisplay(const RadiositySystem& system, const Visibility& visibility,
                    const Camera& camera, const DisplaySettings& settings,
                    Interrupter* interrupter) {
    const CameraRays rays(camera);
    const SolutionField field(system, system.basis().order() > 1 ? 2 : 0);
    const Scene& scene = system.scene();
    Image image(camera.width, camera.height);
    const int grid = std::max(1, int(std::ceil(std::sqrt(double(std::max(1, settings.spp))))));
    ProgressTask progress(interrupter, "Display", std::uint64_t(camera.height));
    tbb::parallel_for(tbb::blocked_range<int>(0, camera.height), [&](const auto& range) {
        for (int y = range.begin(); y != range.end(); ++y) {
            Rng rng(HashSeed(settings.seed, std::uint64_t(y), 0x64697370ULL));
            for (int x = 0; x < camera.width; ++x) {
                Rgb sum;
                for (int sy = 0; sy < grid; ++sy) {
                    for (int sx = 0; sx < grid; ++sx) {
                        const double px = x + (sx + rng.Uniform()) / grid;
                        const double py = y + (sy + rng.Uniform()) / grid;
                        std::uint32_t s = 0;
                        Vec3 p;
                        if (!ResolveVisibleSurface(scene, visibility, rays.eye(),
                                                   rays.Direction(px, py), &s, &p))
                            continue;
                        const Vec2 uv = scene.surfaces[s].shape.ParameterOf(p);
                        const Rgb b = settings.smooth ? field.RadiosityAt(s, uv.x, uv.y)
                                                      : field.LeafRadiosityAt(s, uv.x, uv.y);
                        sum += b;
                        // The directional part (glossy bins) of the leaf toward the eye.
                        if (system.HasExtensions()) {
                            const NodeId leaf = system.hierarchy().Locate(s, uv.x, uv.y);
                            sum += system.OutgoingRadiance(leaf, -rays.Direction(px, py)) *
                                   float(std::numbers::pi);
                        }
                    }
                }
                image.at(x, y) = sum * float(1.0 / (std::numbers::pi * grid * grid));
            }
            progress.Advance();
        }
    });
    return image;
}

}  // namespace wavelux
