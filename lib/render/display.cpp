#include "render/display.h"

#include <algorithm>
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

namespace {

// The side of the front copy `s` that a ray along `dir` sees: `s` itself or its back copy;
// false for a one-sided surface seen from behind.
bool SeenSide(const Scene& scene, std::uint32_t s, const Vec3& dir, std::uint32_t* surface) {
    if (Dot(scene.surfaces[s].normal, dir) > 0) {
        if (scene.surfaces[s].twin < 0) return false;
        s = std::uint32_t(scene.surfaces[s].twin);
    }
    *surface = s;
    return true;
}

}  // namespace

bool ResolveVisibleSurface(const Scene& scene, const Visibility& visibility, const Vec3& origin,
                           const Vec3& dir, std::uint32_t* surface, Vec3* point) {
    const RayHit hit = visibility.Intersect(origin, dir);
    if (!hit.hit || !SeenSide(scene, hit.surface, dir, surface)) return false;
    *point = hit.point;
    return true;
}

bool TraceFromSurface(const Scene& scene, const Visibility& visibility, const Vec3& origin,
                      const Vec3& dir, std::uint32_t self, double tmin, std::uint32_t* surface,
                      Vec3* point, double* distance) {
    const Surface& own = scene.surfaces[self];
    const std::uint32_t front = own.back_side ? std::uint32_t(own.twin) : self;
    double from = tmin;
    for (int attempt = 0; attempt < 4; ++attempt) {
        const RayHit hit = visibility.Intersect(origin, dir, from);
        if (!hit.hit) return false;
        if (hit.surface == front) {
            from = hit.t * (1.0 + 1e-6) + tmin;
            continue;
        }
        if (!SeenSide(scene, hit.surface, dir, surface)) return false;
        *point = hit.point;
        *distance = hit.t;
        return true;
    }
    return false;
}

double SurfaceRayOffset(const Scene& scene) {
    const Bounds3 b = scene.Bounds();
    return 1e-6 * (b.Empty() ? 1.0 : std::max(1e-30, Length(b.Diagonal())));
}

Image RenderDisplay(const RadiositySystem& system, const Visibility& visibility,
                    const Camera& camera, const DisplaySettings& settings,
                    Interrupter* interrupter) {
    const CameraRays rays(camera);
    const SolutionField field(system, DisplayExtraLevels(system));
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
                if (!ResolveVisibleSurface(scene, visibility, rays.Origin(view), view, &s, &p))
                    return;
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
