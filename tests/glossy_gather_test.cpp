// Glossy final gather (render/glossy_gather.h) on the glossy Cornell box against the reference
// path tracer, for the radiance transport and for diffuse transport with glossy gathering, and
// from a second camera rendered from the same solution.

#include <catch2/catch.hpp>

#include <memory>

#include <cstdlib>
#include <string>
#include "io/exr.h"
#include "io/png.h"
#include "metrics/image_metrics.h"
#include "pipeline/solve_run.h"
#include "radiance/glossy_transport.h"
#include "reference/path_tracer.h"
#include "render/final_gather.h"
#include "scene/loader.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// The glossy Cornell box solved with the radiance transport or the diffuse one (glossy lobes
// then only in the final gather), at ε; the refiner's seed 0 and the solver's 1e-3 tolerance.
SolveRun Solve(bool radiance, double eps) {
    SolveSettings settings;
    settings.seed = 0;
    settings.eps = eps;
    settings.tolerance = 1e-3;
    settings.transport = radiance ? TransportMode::Radiance : TransportMode::Radiosity;
    return RunSolve(BuiltinCornellBox(true), settings, nullptr);
}

// Noise-corrected relative RMSE of the final gather against a path-traced reference over the
// interior pixels (no silhouettes or emitters, where both images estimate a pixel integral
// over a discontinuity and their sampling noise, not the solution, would dominate).
double GatherError(const SolveRun& s, const Camera& camera, std::uint64_t seed) {
    FinalGatherSettings gs;
    gs.spp = 16;
    gs.sources = GatherSources::All;
    const Image gathered = RenderFinalGather(*s.system, *s.visibility, camera, gs, nullptr).image;
    ReferenceSettings rs;
    rs.spp = 2048;
    rs.seed = seed;
    Image stderr_img;
    const Image reference =
        RenderReference(s.scene, *s.visibility, camera, rs, nullptr, &stderr_img);
    const std::vector<std::uint8_t> interior = InteriorPixelMask(s.scene, *s.visibility, camera);
    if (const char* dir = std::getenv("WAVELUX_TEST_IMAGES")) {
        const std::string base = std::string(dir) + "/glossy_" + std::to_string(seed);
        WriteExr(base + "_gather.exr", gathered, {});
        WriteExr(base + "_reference.exr", reference, {});
        WritePngPreview(base + "_gather.png", gathered);
        WritePngPreview(base + "_reference.png", reference);
    }
    return NoiseCorrectedRelativeRmse(gathered, reference, stderr_img, &interior);
}

}  // namespace

TEST_CASE("glossy Cornell box: final gather agrees with the path tracer",
          "[glossy][gather][slow]") {
    // The path tracer samples the same BRDFs (bsdf/brdf.h) without any discretisation: its
    // image is an unbiased estimate of the scene's radiance. The final gather re-evaluates the
    // glossy reflection of every linked source at each pixel, so directly seen highlights are
    // exact up to its stratified sampling; what remains is the object-space solution seen in
    // reflections and the diffuse interreflection (bins of the glossy sources, mesh). The
    // bound is 5% relative RMSE, the glossy pipeline's accuracy target. Every linked source is
    // re-gathered (as in the diffuse Cornell test); gathering only the emitters adds the element
    // mesh of the indirect light at this ε. Set WAVELUX_TEST_IMAGES=DIR to keep the images.
    const SolveRun s = Solve(true, 2e-4);
    Camera camera = s.scene.camera;
    camera.width = camera.height = 40;
    const double front = GatherError(s, camera, 7);
    // A second view from the same solution: high in a front corner, looking down across the
    // floor toward the glossy block.
    Camera side = camera;
    side.eye = {60, 420, 20};
    side.target = {360, 80, 400};
    side.fov_deg = 55;
    const double second = GatherError(s, side, 8);
    // Diffuse transport with the glossy lobes only in the final gather: the reflections of
    // the surfaces are right, but the light the lobes send onward is lost.
    const SolveRun d = Solve(false, 2e-4);
    const double diffuse = GatherError(d, camera, 9);
    WARN("glossy Cornell box, relative RMSE vs path tracer: radiance transport "
         << front << " (second view " << second << "), radiosity transport + glossy gather "
         << diffuse);
    CHECK(front < 0.05);
    CHECK(second < 0.05);
}
