// `wavelux bench --suite wavelet`: the four bases at an ε sweep on two scenes, with the
// pointwise error of the element expansions (FieldError) against
//   two-squares  the closed form: a unit receiver (ρ = 0.5) under a unit emitter at distance 1
//                sees B(x) = ρ π L_e F(x → emitter), Lambert's point form factor, exactly
//                (neither square sees itself and the emitter does not reflect);
//   cornell      a fine m3 solution (the smoothest basis, far below the sweep's ε).
// The last case, "summary", reports per scene and basis the cheapest sweep point (by solve
// time) whose relative L² error is at most 1% and the basis that got there cheapest, and the
// lowest error each basis reached with its cost.

#include <fmt/format.h>

#include <map>
#include <memory>
#include <mutex>

#include "bench/bench_case.h"
#include "kernel/kernel.h"
#include "metrics/field_error.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

constexpr std::size_t kFieldSamples = 40000;
constexpr double kTargetError = 0.01;

Scene TwoSquaresScene() {
    Scene s;
    Material receiver;
    receiver.name = "receiver";
    receiver.diffuse = Rgb(0.5f);
    Material emitter;
    emitter.name = "emitter";
    emitter.emission = Rgb(1.0f);
    const std::uint32_t r = s.AddMaterial(receiver), e = s.AddMaterial(emitter);
    s.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, r, "receiver", {});  // faces +z
    s.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, e, "emitter", {});   // faces −z
    s.Finalize();
    return s;
}

struct SweepPoint {
    std::string scene, basis;
    double eps = 0, seconds = 0, error = 0;
    std::size_t links = 0, memory = 0;
};

struct WaveletState {
    std::mutex mutex;
    std::unique_ptr<SolveRun> cornell_reference;
    nlohmann::json reference_info;
    std::vector<SweepPoint> points;
};

SolveSettings SweepSettings(const std::string& basis, double eps) {
    SolveSettings s;
    ApplySetting(s, *FindSetting("basis"), basis, "basis");
    s.eps = eps;
    s.min_area = 1e-6;  // let ε, not the area limit, decide the refinement
    return s;
}

const SolveRun& CornellReference(WaveletState& state) {
    if (!state.cornell_reference) {
        SolveSettings fine = SweepSettings("m3", 4e-6);
        fine.min_area = 4e-6;
        fine.visibility_rays = 32;
        fine.tolerance = 1e-6;
        Timer t;
        state.cornell_reference =
            std::make_unique<SolveRun>(RunSolve(BuiltinCornellBox(), fine, nullptr));
        state.reference_info = {{"basis", "m3"},
                                {"eps", fine.eps},
                                {"min_area", fine.min_area},
                                {"visibility_rays", fine.visibility_rays},
                                {"links", state.cornell_reference->system->links().size()},
                                {"seconds", t.Seconds()}};
    }
    return *state.cornell_reference;
}

BenchCase SweepCase(std::shared_ptr<WaveletState> state, const std::string& scene,
                    const std::string& basis, double eps) {
    const std::string name = fmt::format("{}-{}-eps{:g}", scene, basis, eps);
    return {name, [=]() {
                const bool cornell = scene == "cornell";
                const SolveRun* reference = cornell ? &CornellReference(*state) : nullptr;
                const SolveRun run = RunSolve(cornell ? BuiltinCornellBox() : TwoSquaresScene(),
                                              SweepSettings(basis, eps), nullptr);
                FieldError err;
                if (cornell) {
                    err = CompareField(*run.system, *reference->system, kFieldSamples);
                } else {
                    const Polygon emitter = run.scene.surfaces[1].shape;
                    const Vec3 n = run.scene.surfaces[0].normal;
                    const float be = run.system->EmittedRadiosity(1)[0];
                    err = CompareField(
                        *run.system,
                        [&](std::uint32_t, double, double, const Vec3& p) {
                            return Rgb(
                                float(0.5 * be * PointToPolygonFormFactorOneSided(p, n, emitter)));
                        },
                        kFieldSamples);
                }
                const RadiositySystem& sys = *run.system;
                const double seconds = run.result.refine_seconds + run.result.solve_seconds;
                const std::size_t memory =
                    sys.hierarchy().MemoryBytes() + sys.links().MemoryBytes();
                const int m2 = sys.basis().size();
                nlohmann::json j = {{"scene", scene},
                                    {"basis", basis},
                                    {"eps", eps},
                                    {"elements", sys.hierarchy().size()},
                                    {"links", sys.links().size()},
                                    {"coefficients", sys.hierarchy().size() * std::size_t(3 * m2)},
                                    {"coupling_entries", sys.links().size() * std::size_t(m2 * m2)},
                                    {"refine_solve_seconds", seconds},
                                    {"memory_bytes", memory},
                                    {"relative_l2_error", err.relative_l2},
                                    {"relative_max_error", err.relative_max},
                                    {"error_samples", err.samples},
                                    {"iterations", run.result.total_iterations},
                                    {"settings", SettingsJson(run.settings)}};
                if (cornell) j["reference"] = state->reference_info;
                const std::lock_guard<std::mutex> lock(state->mutex);
                // Repeats replace the earlier result of the same point.
                std::erase_if(state->points, [&](const SweepPoint& p) {
                    return p.scene == scene && p.basis == basis && p.eps == eps;
                });
                state->points.push_back(
                    {scene, basis, eps, seconds, err.relative_l2, sys.links().size(), memory});
                return j;
            }};
}

}  // namespace

std::vector<BenchCase> WaveletCases() {
    auto state = std::make_shared<WaveletState>();
    const char* bases[] = {"haar", "f2", "m2", "m3"};
    std::vector<BenchCase> cases;
    for (const char* basis : bases)
        for (double eps : {1e-3, 1e-4, 1e-5})
            cases.push_back(SweepCase(state, "two-squares", basis, eps));
    for (const char* basis : bases)
        for (double eps : {1.6e-4, 4e-5, 1e-5})
            cases.push_back(SweepCase(state, "cornell", basis, eps));
    cases.push_back({"summary", [state]() {
                         const std::lock_guard<std::mutex> lock(state->mutex);
                         nlohmann::json out = nlohmann::json::object();
                         for (const std::string scene : {"two-squares", "cornell"}) {
                             nlohmann::json per = nlohmann::json::object();
                             std::string best;
                             double best_seconds = 1e300;
                             // Lowest error each basis reached, with its cost.
                             for (const SweepPoint& p : state->points) {
                                 if (p.scene != scene) continue;
                                 auto& slot = per["lowest_error"][p.basis];
                                 if (!slot.is_null() &&
                                     slot["relative_l2_error"].get<double>() <= p.error)
                                     continue;
                                 slot = {{"eps", p.eps},
                                         {"seconds", p.seconds},
                                         {"links", p.links},
                                         {"relative_l2_error", p.error}};
                             }
                             for (const SweepPoint& p : state->points) {
                                 if (p.scene != scene || p.error > kTargetError) continue;
                                 auto& slot = per["to_1pct"][p.basis];
                                 if (!slot.is_null() && slot["seconds"].get<double>() <= p.seconds)
                                     continue;
                                 slot = {{"eps", p.eps},
                                         {"seconds", p.seconds},
                                         {"links", p.links},
                                         {"memory_bytes", p.memory},
                                         {"relative_l2_error", p.error}};
                                 if (p.seconds < best_seconds)
                                     best_seconds = p.seconds, best = p.basis;
                             }
                             per["cheapest_to_1pct"] = best.empty() ? "none" : best;
                             out[scene] = per;
                         }
                         return out;
                     }});
    return cases;
}

}  // namespace wavelux::tools
