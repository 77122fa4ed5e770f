#pragma once
// Direct display of a solution: primary rays from the scene camera, radiance L = B/π from the
// continuous reconstruction (SolutionField) at each hit, plus the directional part the
// transport extensions keep toward the eye (a glossy element's bins, as they are). Fast; shows the
// element solution as it is (used for previews, debugging, and as a layer beside the final gather).

#include <cstdint>

#include "geometry/vec.h"
#include "io/image.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class Interrupter;
struct Camera;
struct Scene;

struct DisplaySettings {
    int spp = 4;  // stratified samples per pixel (rounded up to a square)
    std::uint64_t seed = 0;
    bool smooth = true;  // false: show the leaf values (blocky)
};

Image RenderDisplay(const RadiositySystem& system, const Visibility& visibility,
                    const Camera& camera, const DisplaySettings& settings,
                    Interrupter* interrupter);

// The surface seen from `origin` along `dir` and the side it is seen from (the back copy of a
// two-sided surface, when seen from behind). Returns false for misses and one-sided surfaces
// seen from behind.
bool ResolveVisibleSurface(const Scene& scene, const Visibility& visibility, const Vec3& origin,
                           const Vec3& dir, std::uint32_t* surface, Vec3* point);
// The same for a ray leaving a point of surface `self` along unit `dir`: from distance `tmin`
// on, skipping hits on `self`'s plane (numerical self-intersections); `distance` receives the
// hit's distance.
bool TraceFromSurface(const Scene& scene, const Visibility& visibility, const Vec3& origin,
                      const Vec3& dir, std::uint32_t self, double tmin, std::uint32_t* surface,
                      Vec3* point, double* distance);
// The tmin TraceFromSurface() needs in `scene`: 1e-6 of its bounding box diagonal.
double SurfaceRayOffset(const Scene& scene);

}  // namespace wavelux
