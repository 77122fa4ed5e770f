#pragma once
// What the image suites (`gather`, `glossy`) measure against: a high-spp path-traced reference
// of one view of a solved scene, and timed renders of that view compared with it.

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/image.h"
#include "pipeline/solve_run.h"
#include "render/final_gather.h"

namespace wavelux::tools {

struct ReferenceView {
    Camera camera;
    Image reference, reference_stderr;   // the path-traced mean and its standard error
    std::vector<std::uint8_t> interior;  // InteriorPixelMask: pixels the error is taken over
    double reference_seconds = 0;        // the reference render alone

    // Relative RMSE of `test` over the interior pixels with the reference's noise removed.
    double Error(const Image& test) const;
};

// Renders the reference of `camera` at `spp` paths per pixel from `seed`.
ReferenceView MakeReferenceView(const SolveRun& run, const Camera& camera, int spp,
                                std::uint64_t seed);

// The final gather of `run` for `camera`; its wall time in `seconds`.
Image TimedGather(const SolveRun& run, const Camera& camera, int spp, GatherSources sources,
                  double& seconds);

// The path tracer (seed 7) at each of `spps` on the view: [{spp, seconds, relative_rmse}].
nlohmann::json PathTracerSweep(const SolveRun& run, const ReferenceView& view,
                               std::initializer_list<int> spps);

// Path-tracing error falls like spp^(-1/2), so time like error^(-2): the seconds to reach
// `target` from a render that took `seconds` for `error`.
double SecondsToError(double seconds, double error, double target);

}  // namespace wavelux::tools
