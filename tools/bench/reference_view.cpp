#include "reference_view.h"

#include "metrics/image_metrics.h"
#include "reference/path_tracer.h"
#include "util/timer.h"

namespace wavelux::tools {

double ReferenceView::Error(const Image& test) const {
    return NoiseCorrectedRelativeRmse(test, reference, reference_stderr, &interior);
}

ReferenceView MakeReferenceView(const SolveRun& run, const Camera& camera, int spp,
                                std::uint64_t seed) {
    ReferenceView view;
    view.camera = camera;
    ReferenceSettings rs;
    rs.spp = spp;
    rs.seed = seed;
    Timer t;
    view.reference = RenderReference(run.scene, *run.visibility, view.camera, rs, nullptr,
                                     &view.reference_stderr);
    view.reference_seconds = t.Seconds();
    view.interior = InteriorPixelMask(run.scene, *run.visibility, view.camera);
    return view;
}

Image TimedGather(const SolveRun& run, const Camera& camera, int spp, GatherSources sources,
                  double& seconds) {
    FinalGatherSettings gs = MakeFinalGatherSettings(run.settings);
    gs.spp = spp;
    gs.sources = sources;
    Timer t;
    Image image = RenderFinalGather(*run.system, *run.visibility, camera, gs, nullptr).image;
    seconds = t.Seconds();
    return image;
}

nlohmann::json PathTracerSweep(const SolveRun& run, const ReferenceView& view,
                               std::initializer_list<int> spps) {
    nlohmann::json sweep = nlohmann::json::array();
    for (int spp : spps) {
        ReferenceSettings rs;
        rs.spp = spp;
        rs.seed = 7;
        Timer t;
        const Image img = RenderReference(run.scene, *run.visibility, view.camera, rs, nullptr);
        const double seconds = t.Seconds();
        sweep.push_back({{"spp", spp}, {"seconds", seconds}, {"relative_rmse", view.Error(img)}});
    }
    return sweep;
}

double SecondsToError(double seconds, double error, double target) {
    return seconds * (error / target) * (error / target);
}

}  // namespace wavelux::tools
