// Glossy final gather (render/glossy_gather.h) on the glossy Cornell box against the reference
// path tracer, for the radiance transport and for diffuse transport with glossy gathering, and
// from a second camera rendered from the same solution.

#include <catch2/catch.hpp>

#include <memory>

#include <cstdlib>
#include <string>
#include "io/exr.h"
#include "io/png.h"
#include "radiance/glossy_transport.h"
#include "render/final_gather.h"
#include "render/image_metrics.h"
#include "render/path_tracer.h"
#include "scene/loader.h"
#include "solver/solver.h"
#include "solver/system.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

struct GlossyBox {
    Scene scene;
    std::unique_ptr<Visibility> vis;
    std::unique_ptr<RadiositySystem> sys;
};

std::unique_ptr<GlossyBox> Solve(bool radiance, double eps) {
    auto s = std::make_unique<GlossyBox>();
    s->scene = BuiltinCornellBox(true);
    s->vis = std::make_unique<Visibility>(s->scene);
    s->sys = std::make_unique<RadiositySystem>(s->scene, MakeBasis("haar"));
    if (radiance) GlossyTransport::Attach(*s->sys);
    HierarchicalSettings hs;
    hs.refine.eps = eps;
    hs.refine.min_area = 1e-4 * s->scene.TotalArea();
    hs.refine.min_visibility_area = hs.refine.min_area;
    SolveHierarchical(*s->sys, *s->vis, hs, nullptr);
    return s;
}

// Noise-corrected relative RMSE of the final gather against a path-traced reference over the
// interior pixels (no silhouettes or emitters, where both images estimate a pixel integral
// over a discontinuity and their sampling noise, not the solution, would dominate).
double GatherError(const GlossyBox& s, const Camera& camera, std::uint64_t seed) {
    FinalGatherSettings gs;
    gs.spp = 16;
    gs.sources = GatherSources::All;
    const Image gathered = RenderFinalGather(*s.sys, *s.vis, camera, gs, nullptr).image;
    ReferenceSettings rs;
    rs.spp = 2048;
    rs.seed = seed;
    Image stderr_img;
    const Image reference = RenderReference(s.scene, *s.vis, camera, rs, nullptr, &stderr_img);
    const std::vector<std::uint8_t> interior = InteriorPixelMask(s.scene, *s.vis, camera);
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

TEST_CASE("glossy Cornell box: final gather agrees with the path tracer", "[glossy][gather]") {
    // The path tracer samples the same BRDFs (bsdf/brdf.h) without any discretisation: its
    // image is an unbiased estimate of the scene's radiance. The final gather re-evaluates the
    // glossy reflection of every linked source at each pixel, so directly seen highlights are
    // exact up to its stratified sampling; what remains is the object-space solution seen in
    // reflections and the diffuse interreflection (bins of the glossy sources, mesh). The
    // issue's bound is 5% relative RMSE. Every linked source is re-gathered (as in the diffuse
    // Cornell test); gathering only the emitters adds the element mesh of the indirect light
    // (5.05% here at this ε). Set WAVELUX_TEST_IMAGES=DIR to keep the images.
    auto s = Solve(true, 2e-4);
    Camera camera = s->scene.camera;
    camera.width = camera.height = 40;
    const double front = GatherError(*s, camera, 7);
    // A second view from the same solution: high in a front corner, looking down across the
    // floor toward the glossy block.
    Camera side = camera;
    side.eye = {60, 420, 20};
    side.target = {360, 80, 400};
    side.fov_deg = 55;
    const double second = GatherError(*s, side, 8);
    // Diffuse transport with the glossy lobes only in the final gather: the reflections of
    // the surfaces are right, but the light the lobes send onward is lost.
    auto d = Solve(false, 2e-4);
    const double diffuse = GatherError(*d, camera, 9);
    WARN("glossy Cornell box, relative RMSE vs path tracer: radiance transport "
         << front << " (second view " << second << "), radiosity transport + glossy gather "
         << diffuse);
    CHECK(front < 0.05);
    CHECK(second < 0.05);
}
