#include "render/display.h"

#include <cmath>

#include "render/camera_rays.h"
#include "render/pixel_loop.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"
#include "util/math.h"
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
    const PixelStrata strata(grid * grid);
    const DirectionalRadiance* directional = system.directional();
    struct NoTile {};
    ForEachPixel<NoTile>(
        camera.width, camera.height, settings.seed, 0x64697370ULL, "Display", interrupter,
        [&](int x, int y, Rng& rng, NoTile&) {
            Rgb sum;
            strata.ForEach(rng, [&](int, const Vec2& offset) {
                const Vec3 view = rays.Direction(x + offset.x, y + offset.y);
                std::uint32_t s = 0;
                Vec3 p;
                if (!ResolveVisibleSurface(scene, visibility, rays.eye(), view, &s, &p)) return;
                const Vec2 uv = scene.surfaces[s].shape.ParameterOf(p);
                sum += settings.smooth ? field.RadiosityAt(s, uv.x, uv.y)
                                       : field.LeafRadiosityAt(s, uv.x, uv.y);
                // The directional part (glossy bins) of the leaf toward the eye.
                if (directional) {
                    const NodeId leaf = system.hierarchy().Locate(s, uv.x, uv.y);
                    sum += directional->OutgoingRadiance(system, leaf, -view) * float(kPi);
                }
            });
            image.at(x, y) = sum * float(kInvPi / strata.size());
        },
        [](NoTile&) {});
    return image;
}

}  // namespace wavelux
