// The runs of the clustering study: the settings of a run (the solve defaults at one ε and
// clustering mode), timed solves with their counts, phase times and peak memory, the errors
// against the reference, and the fine solve that is the reference when none is given.
// Per surface, L is the RGB mean of the solution's average radiosity over π; the errors are
// |L − L_ref| / L_ref over the surfaces brighter than kDarkSurfaceFraction × the brightest.
// Against an image, each run is rendered by final gather and compared pixel by pixel.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "clustering/cluster_transport.h"
#include "metrics/image_metrics.h"
#include "peak_rss.h"
#include "pipeline/solve_run.h"
#include "render/final_gather.h"
#include "study/study.h"
#include "util/log.h"
#include "util/math.h"
#include "util/timer.h"

namespace wavelux::tools::study {
namespace {

// The default reference is solved at this fraction of the smallest ε of the sweep.
constexpr double kReferenceEpsFactor = 0.25;

// Per surface the RGB mean of its average radiance, L = B / π for the Lambertian radiosity B.
std::vector<double> MeanRadiance(const SolveRun& run) {
    std::vector<double> out(run.scene.surfaces.size());
    for (std::uint32_t i = 0; i < out.size(); ++i)
        out[i] = double(run.system->solution().Average(i).Average()) / kPi;
    return out;
}

// Relative errors of `test` against `ref` per surface: RMS, maximum and area-weighted mean.
Errors SurfaceErrors(const std::vector<double>& test, const std::vector<double>& ref,
                     const Scene& scene) {
    Errors e;
    double peak = 0;
    for (double r : ref) peak = std::max(peak, r);
    const double floor = kDarkSurfaceFraction * peak;
    double sum2 = 0, sum_area = 0, sum_area_e = 0, max = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        if (!(ref[i] > floor)) {
            ++e.skipped;
            continue;
        }
        const double rel = std::abs(test[i] - ref[i]) / ref[i];
        const double area = scene.surfaces[i].area;
        sum2 += rel * rel;
        max = std::max(max, rel);
        sum_area += area;
        sum_area_e += area * rel;
        ++e.compared;
    }
    if (e.compared > 0) {
        e.rms = std::sqrt(sum2 / double(e.compared));
        e.max = max;
        e.area_mean = sum_area > 0 ? sum_area_e / sum_area : 0.0;
    }
    return e;
}

SolveRun TimedSolve(const Scene& scene, const SolveSettings& settings, Interrupter* progress,
                    double& seconds) {
    Timer t;
    SolveRun run = RunSolve(Scene(scene), settings, progress);
    seconds = t.Seconds();
    return run;
}

}  // namespace

SolveSettings StudySettings(double eps, const std::string& clustering) {
    SolveSettings s;  // the defaults of `wavelux solve`
    s.eps = eps;
    ApplySetting(s, *FindSetting("clustering"), clustering, "clustering");
    s.oracle = ResolveOracle(s);
    return s;
}

void ComputeFineReference(SceneStudy& st, double min_eps, std::size_t max_unclustered,
                          Interrupter* progress) {
    SceneReference& ref = st.reference;
    const bool unclustered = st.scene.surfaces.size() <= max_unclustered;
    ref.kind = unclustered ? ReferenceKind::FineUnclustered : ReferenceKind::FineOriented;
    ref.eps = kReferenceEpsFactor * min_eps;
    Log::Info("{}: reference solve ({}, ε = {:g})", st.scene.source,
              unclustered ? "unclustered" : "oriented clusters", ref.eps);
    const SolveRun run = TimedSolve(
        st.scene, StudySettings(ref.eps, unclustered ? "none" : "oriented"), progress, ref.seconds);
    ref.links = run.system->links().size();
    ref.radiance = MeanRadiance(run);
}

RunRow StudyRun(const SceneStudy& st, double eps, const std::string& mode,
                std::size_t max_unclustered, Interrupter* progress) {
    RunRow row;
    row.eps = eps;
    row.mode = mode;
    const std::size_t k = st.scene.surfaces.size();
    if (mode == "none" && k > max_unclustered) {
        row.skipped = true;
        row.skip_reason = fmt::format("k = {} > --max-unclustered {} (k² = {} pairs)", k,
                                      max_unclustered, PairCount(k));
        return row;
    }
    ResetPeakRss();
    double seconds = 0;
    SolveRun run = TimedSolve(st.scene, StudySettings(eps, mode), progress, seconds);
    const RadiositySystem& sys = *run.system;
    row.elements = sys.hierarchy().size();
    row.links = sys.links().size();
    row.links_by_kind = nlohmann::json::object();
    for (int kind = 0; kind < kLinkKindCount; ++kind) {
        const std::size_t n = sys.links().CountKind(LinkKind(kind));
        row.links_by_kind[ToString(LinkKind(kind))] = n;
        if (LinkKind(kind) == LinkKind::Surface) row.surface_links += n;
        if (LinkKind(kind) == LinkKind::Cluster) row.cluster_links += n;
    }
    row.clusters = run.clusters ? run.clusters->cluster_count() : 0;
    row.times = run.times;
    for (const char* phase : {"bvh", "clustering", "linking", "refinement", "solve"})
        row.times.try_emplace(phase, 0.0);
    row.times["total"] = seconds;
    row.peak_rss = PeakRssBytes();
    row.iterations = run.result.total_iterations;
    row.converged = run.result.converged;
    row.budget_reached = run.result.budget_reached;
    row.residual = run.result.last.residual;

    const SceneReference& ref = st.reference;
    if (ref.per_surface()) {
        row.errors = SurfaceErrors(MeanRadiance(run), ref.radiance, st.scene);
    } else {
        Timer render;
        FinalGatherSettings gs;
        gs.spp = kGatherSpp;
        gs.shadow_rays = kGatherShadowRays;
        gs.seed = run.settings.seed;
        const FinalGatherImages img =
            RenderFinalGather(sys, *run.visibility, run.scene.camera, gs, progress);
        row.render_seconds = render.Seconds();
        const ImageComparison cmp = CompareImages(img.image, ref.image);
        row.errors.rms = cmp.overall.relative_rmse;
        row.errors.area_mean = cmp.overall.mean_abs_relative_error;
        row.errors.compared = cmp.pixels;
        row.errors.skipped = cmp.nonfinite_pixels;
    }
    Log::Info("{}: ε {:g} {}: {} links, {:.2f} s, error {:.3g}", st.scene.source, eps, mode,
              row.links, seconds, row.errors.rms);
    return row;
}

}  // namespace wavelux::tools::study
