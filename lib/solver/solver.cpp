#include "solver/solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "oracle/importance_oracle.h"
#include "oracle/link_kind_oracle.h"
#include "oracle/oracle.h"
#include "solver/gather_push_pull.h"
#include "system/radiosity_system.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/log.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux {
namespace {

StatCounter g_iterations("Solve/iterations");
StatCounter g_shots("Solve/southwell shots");

// Re-solves after the last pass on what adaptive representations added.
constexpr int kRepresentationRounds = 2;

// Changes are measured relative to the largest reflected radiosity: the part of the solution
// iteration changes (a scene's emitters may be orders of magnitude brighter). Before any light
// has been reflected, the emitted radiosity stands in.
// True when every radiosity coefficient is finite. The convergence measures are maxima, which
// would hide a NaN.
bool SolutionFinite(const RadiositySystem& system) {
    const std::vector<float>& b = system.solution().B;
    return std::all_of(b.begin(), b.end(), [](float v) { return std::isfinite(v); });
}

double ConvergenceScale(const RadiositySystem& system, double reflected) {
    if (reflected > 0) return reflected;
    return std::max(1e-30, double(system.MaxEmittedRadiosity()));
}

// Southwell relaxation over root trees: shoot the tree with the largest unshot power.
IterationResult Southwell(RadiositySystem& system, const IterationSettings& settings,
                          ProgressTask& progress) {
    IterationResult result;
    Hierarchy& h = system.hierarchy();
    Solution& sol = system.solution();
    const int stride = sol.stride();
    const std::vector<NodeId> roots = Roots(system);
    // Root of every node, and link indices grouped by the root of their source.
    std::vector<NodeId> root_of(h.size());
    std::vector<std::uint32_t> root_index(h.size(), 0);
    for (std::size_t i = 0; i < roots.size(); ++i) root_index[roots[i]] = std::uint32_t(i);
    for (NodeId n = 0; n < h.size(); ++n) {
        NodeId r = n;
        while (h.node(r).parent != kNoNode) r = h.node(r).parent;
        root_of[n] = r;
    }
    const auto& links = system.links().links();
    std::vector<std::vector<std::uint32_t>> by_source(roots.size());
    for (std::uint32_t i = 0; i < links.size(); ++i)
        by_source[root_index[root_of[links[i].source]]].push_back(i);

    // Start from emission: B = B_e, E = 0, nothing shot yet.
    system.ResetToEmission();
    PushPullAll(system);
    std::vector<float> shot(sol.B.size(), 0.0f);
    auto unshot = [&](std::size_t t) {
        double power = 0, peak = 0;
        for (std::uint32_t li : by_source[t]) {
            const NodeId s = links[li].source;
            for (int k = 0; k < stride; ++k) {
                const double d = std::abs(double(sol.B[std::size_t(s) * stride + k]) -
                                          shot[std::size_t(s) * stride + k]);
                peak = std::max(peak, d);
                power = std::max(power, d * h.node(s).area);
            }
        }
        return std::pair{power, peak};
    };
    std::vector<double> power(roots.size()), peak(roots.size());
    for (std::size_t t = 0; t < roots.size(); ++t) std::tie(power[t], peak[t]) = unshot(t);
    const long max_shots =
        long(settings.max_iterations) * long(std::max<std::size_t>(roots.size(), 1));
    std::vector<char> touched(roots.size());
    long shots = 0;
    double reflected = 0;
    for (; shots < max_shots; ++shots) {
        const std::size_t t =
            std::size_t(std::max_element(power.begin(), power.end()) - power.begin());
        // The scale is refreshed once per sweep-equivalent (a full scan per shot would be O(n k)).
        if (reflected == 0 || shots % long(std::max<std::size_t>(roots.size(), 1)) == 0) {
            reflected = 0;
            for (NodeId n = 0; n < h.size(); ++n) {
                if (!h.node(n).IsLeaf()) continue;
                const Rgb& be = system.EmittedRadiosity(h.Surface(n));
                const Rgb b = sol.Average(n);
                for (int c = 0; c < 3; ++c) reflected = std::max(reflected, double(b[c] - be[c]));
            }
        }
        result.residual =
            *std::max_element(peak.begin(), peak.end()) / ConvergenceScale(system, reflected);
        if (roots.empty() || result.residual < settings.tolerance) {
            result.outcome = SolveOutcome::Converged;
            break;
        }
        std::fill(touched.begin(), touched.end(), 0);
        // Shoot: E_r += K (B_s − B_s,shot) across every link leaving tree t.
        float delta_buf[3 * 81];
        for (std::uint32_t li : by_source[t]) {
            const Link& l = links[li];
            // Gather from a temporary "delta" source by swapping B in place for the call.
            float* bs = sol.B.data() + std::size_t(l.source) * stride;
            const float* ss = shot.data() + std::size_t(l.source) * stride;
            for (int k = 0; k < stride; ++k) delta_buf[k] = bs[k], bs[k] -= ss[k];
            GatherLink(system, li,
                       {sol.E.data() + std::size_t(l.receiver) * stride, std::size_t(stride)});
            for (int k = 0; k < stride; ++k) bs[k] = delta_buf[k];
            touched[root_index[root_of[l.receiver]]] = 1;
        }
        for (std::uint32_t li : by_source[t]) {
            const NodeId s = links[li].source;
            std::copy_n(sol.B.data() + std::size_t(s) * stride, stride,
                        shot.data() + std::size_t(s) * stride);
        }
        power[t] = 0;
        peak[t] = 0;
        for (std::size_t u = 0; u < roots.size(); ++u) {
            if (!touched[u]) continue;
            PushPullTree(system, roots[u], false);
            std::tie(power[u], peak[u]) = unshot(u);
        }
        if (shots % 16 == 0) progress.Advance(16);
    }
    g_shots += shots;
    result.iterations =
        int((shots + long(roots.size()) - 1) / long(std::max<std::size_t>(roots.size(), 1)));
    return result;
}

}  // namespace

const char* ToString(SolverKind kind) {
    switch (kind) {
        case SolverKind::Jacobi:
            return "jacobi";
        case SolverKind::GaussSeidel:
            return "gauss-seidel";
        case SolverKind::Southwell:
            return "southwell";
    }
    return "?";
}

const char* ToString(SolveOutcome outcome) {
    switch (outcome) {
        case SolveOutcome::Converged:
            return "converged";
        case SolveOutcome::IterationLimit:
            return "iteration_limit";
        case SolveOutcome::Cancelled:
            return "cancelled";
        case SolveOutcome::Diverged:
            return "diverged";
    }
    return "?";
}

IterationResult Iterate(RadiositySystem& system, const IterationSettings& settings,
                        Interrupter* interrupter) {
    Timer timer;
    system.SyncSolutionSize();
    ProgressTask progress(interrupter, "Solve",
                          std::uint64_t(std::max(1, settings.max_iterations)));
    IterationResult result;
    if (settings.kind == SolverKind::Southwell && system.HasModules())
        throw SettingsError("the southwell solver does not support " +
                            std::string(system.modules().front()->name()) +
                            " (use jacobi or gauss-seidel)");
    if (settings.kind == SolverKind::Southwell) {
        result = Southwell(system, settings, progress);
    } else {
        const std::vector<NodeId> roots = Roots(system);
        double previous_change = 0;
        int growing = 0;  // sweeps in a row whose change grew
        for (int it = 0; it < settings.max_iterations; ++it) {
            PushPullResult pp;
            if (settings.kind == SolverKind::Jacobi) {
                GatherAll(system);
                pp = PushPullAll(system);
            } else {
                // Module receivers (clusters) are gathered Jacobi-style once per sweep.
                GatherModuleReceivers(system);
                for (NodeId r : roots) pp.Merge(PushPullTree(system, r, true));
                pp.change = std::max(pp.change, system.PullModules());
            }
            ++g_iterations;
            result.iterations = it + 1;
            result.residual = pp.change / ConvergenceScale(system, pp.reflected);
            progress.Advance();
            if (!SolutionFinite(system)) {
                result.residual = std::numeric_limits<double>::infinity();
                result.outcome = SolveOutcome::Diverged;
                break;
            }
            if (result.residual < settings.tolerance) {
                result.outcome = SolveOutcome::Converged;
                break;
            }
            growing = it > 0 && pp.change > previous_change ? growing + 1 : 0;
            previous_change = pp.change;
            if (growing >= kDivergingSweeps) {
                result.outcome = SolveOutcome::Diverged;
                break;
            }
        }
    }
    result.seconds = timer.Seconds();
    return result;
}

HierarchicalResult SolveHierarchical(RadiositySystem& system, const Visibility& visibility,
                                     const HierarchicalSettings& settings,
                                     Interrupter* interrupter) {
    if (!(settings.refine.eps > 0)) throw SettingsError("eps must be positive");
    if (settings.refine.visibility_rays < 0 || settings.refine.visibility_rays > 256)
        throw SettingsError("visibility rays must be in 0..256");
    if (settings.iteration.max_iterations < 1) throw SettingsError("max iterations must be ≥ 1");
    if (!(settings.iteration.tolerance > 0)) throw SettingsError("tolerance must be positive");
    std::unique_ptr<Oracle> oracle = MakeOracle(settings.oracle, settings.norm);
    if (system.HasModules())
        oracle = std::make_unique<LinkKindOracle>(system, std::move(oracle), settings.norm);
    HierarchicalResult out;
    const int levels = std::max(1, settings.multigrid_levels);
    if (settings.importance && levels < 2)
        throw SettingsError(
            "importance needs at least two multigrid passes (the first finds what to weight)");
    std::unique_ptr<ImportanceOracle> weighted;
    for (int level = 0; level < levels; ++level) {
        RefineSettings rs = settings.refine;
        rs.eps = settings.refine.eps * std::pow(4.0, levels - 1 - level);
        if (settings.link_cap) {
            const std::size_t cap = std::max<std::size_t>(1, settings.link_cap(system));
            rs.max_links = rs.max_links ? std::min(rs.max_links, cap) : cap;
        }
        if (level > 0 && settings.importance) {
            Timer t;
            weighted = std::make_unique<ImportanceOracle>(*oracle, settings.importance(system));
            out.importance_seconds += t.Seconds();
        }
        Refiner refiner(system, visibility, weighted ? *weighted : *oracle, rs);
        RefineStats st =
            level == 0 ? refiner.LinkSurfaces(interrupter) : refiner.Rerefine(interrupter);
        st.max_links = rs.max_links;
        Log::Info("refine   eps {:.3g}: {} links ({} kept, {} new), {} nodes, {:.2f} s", rs.eps,
                  st.links, st.kept, st.new_links, system.hierarchy().size(), st.seconds);
        out.refine_seconds += st.seconds;
        out.budget_reached = out.budget_reached || st.budget_reached;
        out.refinements.push_back(st);
        // Coarse passes need only a rough solution to steer the next refinement.
        IterationSettings is = settings.iteration;
        if (level + 1 < levels) is.tolerance = std::max(is.tolerance, 1e-2);
        out.last = Iterate(system, is, interrupter);
        out.total_iterations += out.last.iterations;
        out.solve_seconds += out.last.seconds;
        Log::Info("solve    {}: {} iterations, residual {:.3g}, {:.2f} s", ToString(is.kind),
                  out.last.iterations, out.last.residual, out.last.seconds);
        if (out.last.outcome == SolveOutcome::Diverged) {
            out.diverged = true;
            break;
        }
        // Adaptive module representations (directional trees) follow the solution just found;
        // after the last pass the system is solved again on what they added, a few rounds.
        const bool last = level + 1 == levels;
        for (int round = 0; round < (last ? kRepresentationRounds : 1); ++round) {
            Timer t;
            const std::size_t added = system.RefineModules(
                rs.eps, settings.norm, weighted ? &weighted->weights() : nullptr);
            out.refine_seconds += t.Seconds();
            if (added == 0) break;
            Log::Info("refine   representation: {} coefficients added, {:.2f} s", added,
                      t.Seconds());
            if (!last) break;
            out.last = Iterate(system, is, interrupter);
            out.total_iterations += out.last.iterations;
            out.solve_seconds += out.last.seconds;
            Log::Info("solve    {}: {} iterations, residual {:.3g}, {:.2f} s", ToString(is.kind),
                      out.last.iterations, out.last.residual, out.last.seconds);
            if (out.last.outcome == SolveOutcome::Diverged) out.diverged = true;
        }
        if (out.diverged) break;
    }
    out.converged = out.last.outcome == SolveOutcome::Converged;
    return out;
}

}  // namespace wavelux
