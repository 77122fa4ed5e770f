#pragma once
// Reference images by unbiased Monte Carlo path tracing, the ground truth the hierarchical
// solutions are compared against (`wavelux reference`, `wavelux compare`).
//
// The light transport model:
//   - Reflection by the BRDFs of lib/bsdf/brdf.h: the Lambertian term ρ/π (ρ = Material::diffuse)
//     plus the material's glossy lobe (phong, ward, ggx or constant albedo), if any, evaluated in
//     each surface's shading frame (ShadingFrame), about its interpolated shading normal where
//     the surface has vertex normals (Scene::ShadingNormal; a direction must still leave on the
//     front of the geometric normal). The radiosity core sees only the Lambertian term, so the
//     two agree on purely diffuse, flat-shaded scenes.
//   - Emitters emit radiance L_e = Material::emission from their front side only. A one-sided
//     surface hit from behind is black and absorbs the path. Two-sided materials are handled
//     through their back copies (Scene::Finalize), each of which reflects and emits on its own
//     front side with its own normal and frame, exactly as the solver sees them.
//
// Estimator: next-event estimation on area lights (an emitter surface is chosen with
// probability proportional to its power A·L_e, a point uniformly on it) combined by multiple
// importance sampling (power heuristic, solid-angle densities) with BRDF sampling: cosine-
// weighted for purely diffuse BRDFs, otherwise the lobe mixture of Brdf::Sample with its
// density Brdf::Pdf. A path ends at a black BRDF, when the sampled direction is rejected, or by
// Russian roulette, which starts after rr_depth bounces with survival probability
// min(1, max channel of the path throughput). The only bias is the truncation at max_depth
// bounces (the light that needs more bounces; negligible at 64 for energy-conserving BRDFs).
//
// Pixels are box-filtered: each pixel averages `spp` camera rays whose positions are stratified
// over the pixel (a random subset of the cells of a near-square grid, jittered in each cell, so
// every sample is uniformly distributed over the pixel for any spp). Every pixel draws its random
// numbers from its own stream, HashSeed(seed, x, y), so the image does not depend on the number
// of threads or on the tiling.

#include <cstdint>

#include "io/image.h"

namespace wavelux {

class Interrupter;
class Visibility;
struct Camera;
struct Scene;

struct ReferenceSettings {
    int spp = 64;            // camera paths per pixel, >= 1
    std::uint64_t seed = 1;  // same seed, same image
    int max_depth = 64;      // maximum number of bounces per path, >= 1
    int rr_depth = 3;        // bounces before Russian roulette starts, >= 0
};

// Renders the scene seen by `camera` (its width × height pixels). Progress is reported as the
// phase "Reference"; cancellation through the interrupter throws Cancelled. Throws
// SettingsError for invalid settings or camera sizes.
Image RenderReference(const Scene& scene, const Visibility& visibility, const Camera& camera,
                      const ReferenceSettings& settings, Interrupter* interrupter);

// As above; also fills `standard_error` (when not null) with the per-pixel, per-channel standard
// error of the pixel mean, sqrt(s² / spp) with s² the unbiased sample variance of the pixel's
// path values (0 when spp == 1). Stratification only lowers the true error, so this estimate is
// conservative.
Image RenderReference(const Scene& scene, const Visibility& visibility, const Camera& camera,
                      const ReferenceSettings& settings, Interrupter* interrupter,
                      Image* standard_error);

}  // namespace wavelux
