#pragma once
// The final gather at one surface point (final_gather.h gives the estimator): what the image
// loop of RenderFinalGather shades at each sample, and what lightmap baking evaluates at each
// texel. Built once per solution (it plans which links each leaf re-gathers); Shade() and
// Diffuse() are thread-safe.

#include <cstdint>
#include <memory>

#include "geometry/vec.h"
#include "render/final_gather.h"
#include "util/rgb.h"

namespace wavelux {

class Rng;

// Shadow rays and re-gathered links a sample cost.
struct GatherCounts {
    std::uint64_t rays = 0, links = 0;
};

class PointGather {
  public:
    PointGather(const RadiositySystem& system, const Visibility& visibility,
                const FinalGatherSettings& settings);
    ~PointGather();
    PointGather(const PointGather&) = delete;
    PointGather& operator=(const PointGather&) = delete;

    // Radiance leaving point p of surface `surface` toward unit direction `wo`: the diffuse
    // part, glossy lobes and traced sharp lobes.
    Rgb Shade(std::uint32_t surface, const Vec3& p, const Vec3& wo, Rng& rng,
              GatherCounts& counts) const;
    // Its view-independent diffuse part only: B/π with the strong links re-gathered at p.
    Rgb Diffuse(std::uint32_t surface, const Vec3& p, Rng& rng, GatherCounts& counts) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace wavelux
