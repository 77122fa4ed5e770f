#pragma once
// GlossyGather: the glossy half of the final gather (ALGORITHMS.md §7). At a point y of a
// surface with a glossy lobe, seen along ω_o, it re-evaluates
//
//   L_g(y, ω_o) = Σ_{links p' ← q, p' = the leaf at y or an ancestor}
//                 ∫_q f_g(ω_yx, ω_o) cosθ_y cosθ_x / r² · V(x, y) · L_q(x, ω_xy) dA_x
//
// with fresh shadow rays, where L_q = B_q(x)/π (the solved radiosity, reconstructed smoothly as
// in direct display) plus the source's directional radiance from the transport extension (a
// glossy source). Links a module lumps into one direction (cluster links, and what clusters
// above the surface pass down) are reflected as they arrive, f_g(ω_i, ω_o)·E_i, from the
// module's LinkIrradiance()/DirectionalIrradiance(). Each element link is integrated on an n × n
// jittered grid of source points, n from the source's angular size against the lobe width (1 … 6),
// after links whose bound f̂·Ω·L̂ is negligible (together below 0.2% of the total bound) are skipped.
// The diffuse part ρ_d/π · B stays with RenderFinalGather, and so do sharp lobes
// (bsdf/lobe_resolution.h), which it traces instead.

#include <cstdint>
#include <memory>
#include <vector>

#include "bsdf/brdf.h"
#include "geometry/vec.h"
#include "hierarchy/node.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class SolutionField;
class Rng;

class GlossyGather {
  public:
    // Lobes that a grid of `directional_resolution` bins per side cannot resolve are sharp.
    GlossyGather(const RadiositySystem& system, const Visibility& visibility,
                 int directional_resolution);
    ~GlossyGather();

    // True when `surface` has a glossy lobe, and when that lobe is sharp.
    bool IsGlossy(std::uint32_t surface) const { return glossy_[surface] != 0; }
    bool IsSharp(std::uint32_t surface) const { return glossy_[surface] == 2; }
    const Brdf& brdf(std::uint32_t surface) const { return brdf_[surface]; }
    // The shading frame of `surface` at its point y: about the shading normal there
    // (Scene::ShadingNormal), the surface's own frame when it is flat-shaded.
    Frame FrameAt(std::uint32_t surface, const Vec3& y) const;
    // L_g at point y of `surface` (leaf element `leaf`) toward unit world direction `wo`;
    // adds the shadow rays it cast to `*rays`. With `emitters_here`, the part of a sharp lobe
    // (IsSharp()) that the final gather does not trace: the light of the emitting surfaces
    // small enough, seen from y, for the source grid to resolve the lobe over them (their
    // indices are appended to `*emitters_here`, so that the tracer skips its hits on them).
    Rgb Radiance(std::uint32_t surface, NodeId leaf, const Vec3& y, const Vec3& wo, Rng& rng,
                 std::uint64_t* rays, std::vector<std::uint32_t>* emitters_here = nullptr) const;

  private:
    const RadiositySystem& system_;
    const Visibility& visibility_;
    std::unique_ptr<SolutionField> field_;
    std::vector<Brdf> brdf_;
    std::vector<Frame> frame_;
    std::vector<char> glossy_;   // per surface: 0 diffuse, 1 glossy, 2 sharp
    std::vector<Vec3> centre_;   // per node: area centroid of an element (unused for modules)
    std::vector<char> emitter_;  // per surface
    std::vector<Vec3> surface_centre_;  // per surface: area centroid
};

}  // namespace wavelux
