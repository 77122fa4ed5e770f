#pragma once
// Importance: how much each element's radiosity matters for one camera's image (ALGORITHMS.md
// §6), for view-dependent refinement. docs/architecture.md and docs/glossy.md (Importance)
// describe how the modules' adjoints join the solve.
//
// The camera emits importance: the direct importance of a leaf is the fraction of the image's
// pixels (an n × n grid of primary rays) that see it, as a density per unit area,
// w = hits / (n² A). Importance then flows backward along the links of the current solution,
// solving the adjoint of the radiosity system
//     ψ_s = w_s + Σ_{links r ← s} ρ_r K_rs (A_r / A_s) ψ_r
// (K the link's coupling, the form factor from r to s; A_r K_rs = A_s K_sr makes this the
// radiosity equation with the links reversed), with the same push-pull over the element trees:
// gathered importance passes down unchanged and is pulled up area-weighted; B passes
// importance on with ρ_d. Module links and nodes (clusters) and directional radiance (glossy
// elements) are followed through their module's adjoint (ModuleAdjoint); without a
// directional module, a glossy element passes the importance it has directly from the camera
// back along an element link with ρ_d + π f_g(d, ω_eye). A cluster's weight is the largest of
// its children's.
//
// The result is a per-node weight ψ / ψ̄ (ψ̄ the area-weighted mean density over all input
// surfaces; for a directional element the larger of its B's and its directions' summed
// density) clamped to [floor, 1/floor]; ImportanceOracle (oracle/importance_oracle.h)
// multiplies link errors by the receiver's weight, so links into what the camera sees
// (directly or by reflection) refine further and links into what it never sees stop early.
// Directional elements also get a weight per direction (DirectionalAdjoint::BinWeights(),
// clamped alike), with which their module weighs its own representation's errors.

#include <cstdint>
#include <memory>
#include <vector>

#include "oracle/importance_oracle.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class Interrupter;
struct Camera;

struct ImportanceSettings {
    int rays_per_side = 128;  // primary rays: an n × n grid over the image
    int iterations = 30;      // at most this many Jacobi sweeps of the adjoint system
    // Stop when the largest change of a node's importance (or of a glossy bin's, in the units
    // of its weight) falls below tolerance × the largest importance any node or bin has from
    // the links (beyond its direct importance).
    double tolerance = 1e-4;
    double floor = 0.05;  // weights are clamped to [floor, 1 / floor]
};

// Per-node importance densities ψ (per unit area; the camera's measurement of a radiosity
// B is Σ_leaves A ψ_direct B, and of an emission E it is Σ A ψ E) of `system`'s current
// hierarchy and links for `camera`.
std::vector<double> SolveImportanceDensity(const RadiositySystem& system,
                                           const Visibility& visibility, const Camera& camera,
                                           const ImportanceSettings& settings,
                                           Interrupter* interrupter);
// Per-node weights ψ/ψ̄ (the densities above, relative to their area-weighted mean over the
// input surfaces and clamped), and per-direction weights of directional elements, for the
// ImportanceOracle.
ImportanceWeights SolveImportance(const RadiositySystem& system, const Visibility& visibility,
                                  const Camera& camera, const ImportanceSettings& settings,
                                  Interrupter* interrupter);

}  // namespace wavelux
