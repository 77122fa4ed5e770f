#pragma once
// Iterative solution of the linked system (Jacobi, Gauss–Seidel, Southwell) and the complete
// hierarchical radiosity driver: initial linking, solve, and re-refinement with a
// multigridding schedule of decreasing ε.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "oracle/importance_oracle.h"
#include "oracle/oracle.h"
#include "solver/refiner.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class Interrupter;

enum class SolverKind : std::uint8_t { Jacobi, GaussSeidel, Southwell };
const char* ToString(SolverKind kind);  // "jacobi", "gauss-seidel", "southwell"

// Diverged: the largest change grew for kDivergingSweeps sweeps in a row (or the solution
// became non-finite: the residual is then infinite), so the iteration
// cannot converge (a material reflecting more than it receives, couplings summing above 1/ρ).
enum class SolveOutcome { Converged, IterationLimit, Cancelled, Diverged };
inline constexpr int kDivergingSweeps = 8;
const char* ToString(SolveOutcome outcome);

struct IterationSettings {
    SolverKind kind = SolverKind::Jacobi;
    // Stop when the largest change of any leaf radiosity channel (Jacobi, Gauss–Seidel) or
    // the largest unshot radiosity (Southwell) falls below tolerance × the largest reflected
    // radiosity (B − B_e) of any leaf.
    double tolerance = 1e-3;
    int max_iterations = 200;  // sweeps; for Southwell, shots ÷ number of roots
};

struct IterationResult {
    SolveOutcome outcome = SolveOutcome::IterationLimit;
    int iterations = 0;
    double residual = 0;  // last change, relative to max emitted radiosity
    double seconds = 0;
};

// Iterates Gather + PushPull on the current links until converged.
IterationResult Iterate(RadiositySystem& system, const IterationSettings& settings,
                        Interrupter* interrupter);

struct HierarchicalSettings {
    OracleKind oracle = OracleKind::Bf;
    ErrorNorm norm = ErrorNorm::Power;
    RefineSettings refine;
    IterationSettings iteration;
    // Multigridding: the first pass uses eps × 4^(levels−1), each next pass divides it by 4,
    // re-refining the existing links with the current solution; 1 disables it.
    int multigrid_levels = 3;
    // View-dependent refinement: when set, called after each pass but the last with the
    // solved system; its weights (render/importance.h) scale the oracle's errors by the
    // receiver's importance in the next pass (and a directional module's representation
    // errors by its directions'). Needs multigrid_levels ≥ 2.
    std::function<ImportanceWeights(const RadiositySystem&)> importance;
    // A memory budget: when set, called before each pass's refinement with the system as it
    // is; its value caps that pass's links (with refine.max_links, the smaller), so that what
    // the nodes and modules came to hold in the passes before (a glossy element's directional
    // rows) leaves fewer bytes for links.
    std::function<std::size_t(const RadiositySystem&)> link_cap;
};

struct HierarchicalResult {
    IterationResult last;
    int total_iterations = 0;
    std::vector<RefineStats> refinements;
    double refine_seconds = 0, solve_seconds = 0, importance_seconds = 0;
    bool converged = false;
    bool diverged = false;  // a pass's iteration diverged; the passes after it were not run
    bool budget_reached = false;
};

// Links, solves and re-refines `system` as configured. Cancellation throws Cancelled.
HierarchicalResult SolveHierarchical(RadiositySystem& system, const Visibility& visibility,
                                     const HierarchicalSettings& settings,
                                     Interrupter* interrupter);

}  // namespace wavelux
