// Hierarchical radiosity against closed forms (ALGORITHMS.md §9): the furnace, Howell's form
// factors through the whole solver, energy balance, agreement of the three solvers and
// reciprocity of link form factors.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>

#include "basis/basis.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "solver/gather_push_pull.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "uniform_refinement.h"
#include "util/rng.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// The pipeline's settings of a solve at ε with elements down to min_area × the scene's area,
// iterated to a tight tolerance.
SolveSettings Settings(double eps, double min_area, SolverKind kind = SolverKind::Jacobi,
                       ErrorNorm norm = ErrorNorm::Power) {
    SolveSettings s;
    s.norm = norm;
    s.eps = eps;
    s.min_area = min_area;
    s.solver = kind;
    s.tolerance = 1e-6;
    s.max_iterations = 500;
    return s;
}

Scene Furnace(float rho, float emission) {
    Scene s;
    s.AddMaterial(test::MakeMaterial("wall", rho, emission));
    test::AddClosedBox(s, {0, 0, 0}, {1, 1.5, 2}, 0);
    s.Finalize();
    return s;
}

// Two unit squares: an emitter (ρ = 0, L_e = 1) and a receiver (ρ = 0.5) facing it.
Scene TwoSquares(bool perpendicular) {
    Scene s;
    const auto rec = s.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = s.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    s.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, rec, "receiver", {});  // faces +z
    if (perpendicular) {
        // Shares the edge y = 0 … 1 at x = 0, faces +x.
        s.AddPolygon({{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, em, "emitter", {});
    } else {
        s.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, em, "emitter", {});  // faces −z
    }
    s.Finalize();
    return s;
}

// Irradiance-as-radiosity H of each leaf: its own E plus every ancestor's.
double AbsorbedPower(const RadiositySystem& sys) {
    const Hierarchy& h = sys.hierarchy();
    const Solution& sol = sys.solution();
    double absorbed = 0;
    for (NodeId n = 0; n < h.size(); ++n) {
        if (!h.node(n).IsLeaf()) continue;
        Rgb H;
        for (NodeId a = n; a != kNoNode; a = h.node(a).parent) {
            for (int c = 0; c < 3; ++c) H[c] += sol.Ec(a, c)[0];
        }
        const Rgb& rho = sys.Reflectance(h.Surface(n));
        absorbed += double(h.node(n).area) * ((Rgb(1.0f) - rho) * H).Average();
    }
    return absorbed;
}

double EmittedPower(const RadiositySystem& sys) {
    double p = 0;
    for (std::uint32_t s = 0; s < sys.hierarchy().surface_count(); ++s)
        p += sys.scene().surfaces[s].area * sys.EmittedRadiosity(s).Average();
    return p;
}

// True when some vertex of `a` lies strictly behind the plane of `b` and some strictly in
// front of it.
bool Straddles(const RadiositySystem& sys, NodeId a, NodeId b) {
    const ElementShape& sa = sys.hierarchy().shape(a);
    const ElementShape& sb = sys.hierarchy().shape(b);
    bool front = false, back = false;
    for (int i = 0; i < sa.count; ++i) {
        const double d = Dot(Vec3(sa.v[i]) - Vec3(sb.v[0]), Vec3(sb.normal));
        front = front || d > 1e-3;
        back = back || d < -1e-3;
    }
    return front && back;
}

}  // namespace

TEST_CASE("furnace: L = L_e / (1 − ρ) on every surface, every ε and solver", "[solver][slow]") {
    // A closed box whose walls all emit L_e and reflect ρ: every point sees only walls, so
    // B = B_e + ρ B has the uniform solution B = B_e / (1 − ρ). Each receiver point's links
    // cover its hemisphere exactly once, so every surface's area average is exact up to the
    // form-factor quadrature; single elements deviate where a coarse link pushes its average
    // irradiance onto children (HR's Haar approximation), which shrinks with ε.
    const float rho = 0.5f, le = 1.0f;
    const double expected = le / (1.0 - rho);
    for (double eps : {1e-2, 5e-3}) {
        for (SolverKind kind :
             {SolverKind::Jacobi, SolverKind::GaussSeidel, SolverKind::Southwell}) {
            const Scene scene = Furnace(rho, le);
            const SolveRun s =
                RunSolve(scene, Settings(eps, 1e-4, kind, ErrorNorm::Radiance), nullptr);
            INFO("eps " << eps << " solver " << ToString(kind) << " links "
                        << s.system->links().size());
            CHECK(s.result.converged);
            for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
                const double l = s.system->solution().Average(i).Average() / std::numbers::pi;
                INFO("surface " << i);
                CHECK(l == Approx(expected).epsilon(0.005));
            }
            if (kind == SolverKind::Jacobi) {
                const Hierarchy& h = s.system->hierarchy();
                double worst = 0;
                for (NodeId n = 0; n < h.size(); ++n) {
                    if (!h.node(n).IsLeaf()) continue;
                    const double l = s.system->solution().Average(n).Average() / std::numbers::pi;
                    worst = std::max(worst, std::abs(l / expected - 1));
                }
                WARN("furnace eps " << eps << ": " << s.system->links().size()
                                    << " links, largest element deviation " << worst);
            }
        }
    }
}

TEST_CASE("furnace in every basis: L = L_e / (1 − ρ) with the interpolation oracle", "[solver]") {
    // The uniform solution lies in every basis (coefficient 0 only), and each receiver
    // point's links still cover its hemisphere exactly once, so per-surface averages are
    // exact up to quadrature; the higher coefficients only carry quadrature noise.
    const float rho = 0.5f, le = 1.0f;
    const double expected = le / (1.0 - rho);
    // (Haar is covered by the furnace test above.)
    for (const char* basis : {"f2", "m2", "m3"}) {
        const Scene scene = Furnace(rho, le);
        SolveSettings settings = Settings(1e-2, 1e-3, SolverKind::Jacobi, ErrorNorm::Radiance);
        ApplySetting(settings, *FindSetting("basis"), basis, "basis");
        settings.oracle = OracleKind::Interpolation;
        const SolveRun s = RunSolve(scene, settings, nullptr);
        INFO(basis << ": " << s.system->links().size() << " links");
        CHECK(s.result.converged);
        for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
            const double l = s.system->solution().Average(i).Average() / std::numbers::pi;
            INFO("surface " << i);
            CHECK(l == Approx(expected).epsilon(0.005));
        }
    }
}

TEST_CASE("wavelet bases converge like h^M under uniform refinement", "[solver]") {
    // Receiver: unit square, emitter: parallel unit square at height 1 (L_e = 1, offset by
    // half a side so the irradiance is not symmetric). With the receiver split uniformly into
    // 4^L elements, each linked to the whole emitter, the gathered irradiance on an element is
    // the L² projection of the smooth point form factor F(x → emitter) onto the element's M²
    // functions, whose error falls like h^M (h = 2^-L). Measured against Lambert's closed form
    // at 4096 random points; the fitted slope of log error over log h must be within 0.3 of M.
    Scene scene;
    const auto rec = scene.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = scene.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, rec, "receiver", {});
    scene.AddPolygon({{0.5, 0, 1}, {0.5, 1, 1}, {1.5, 1, 1}, {1.5, 0, 1}}, em, "emitter", {});
    scene.Finalize();
    const Polygon emitter = scene.surfaces[1].shape;
    const Polygon receiver = scene.surfaces[0].shape;
    double at_level2[3] = {};
    int bi = 0;
    for (const char* name : {"haar", "m2", "m3"}) {
        RadiositySystem sys(scene, MakeBasis(name));
        const Basis& basis = sys.basis();
        std::vector<NodeId> leaves{0};
        std::vector<double> log_h, log_err;
        for (int level = 1; level <= 5; ++level) {
            test::RefineAndLinkToSource(sys, leaves, 1, emitter);
            // Random points: a regular grid would sit near the projection's superconvergent
            // points on some levels and fake a higher order.
            double err2 = 0;
            Rng rng(11);
            const int samples = 4096;
            for (int a = 0; a < samples; ++a) {
                const double u = rng.Uniform(), v = rng.Uniform();
                double lu = 0, lv = 0;
                const NodeId leaf = sys.hierarchy().Locate(0, u, v, &lu, &lv);
                const double value = basis.Evaluate(4, sys.solution().Ec(leaf, 0), lu, lv);
                // E is the radiosity arriving: F times the emitter's B_e = π L_e.
                const double exact =
                    sys.EmittedRadiosity(1)[0] *
                    PointToPolygonFormFactorOneSided(receiver.At(u, v), receiver.Normal(), emitter);
                err2 += (value - exact) * (value - exact) / samples;
            }
            log_h.push_back(std::log(std::ldexp(1.0, -level)));
            log_err.push_back(0.5 * std::log(err2));
            if (level == 2) at_level2[bi] = std::sqrt(err2);
        }
        // Least-squares slope over levels 2..5 (level 1 is not yet asymptotic).
        const double slope = test::LeastSquaresSlope(log_h, log_err, 1);
        INFO(name << ": slope " << slope << ", rms at h = 1/32 " << std::exp(log_err.back()));
        CHECK(std::abs(slope - basis.order()) < 0.3);
        ++bi;
    }
    // At a fixed subdivision the error falls with M.
    CHECK(at_level2[1] < 0.5 * at_level2[0]);
    CHECK(at_level2[2] < 0.5 * at_level2[1]);
}

TEST_CASE("two squares: receiver radiance = ρ F L_e (Howell)", "[solver]") {
    // The emitter does not reflect, so the receiver's average radiance is exactly ρ·F·L_e with
    // F the area-to-area form factor: parallel unit squares at distance 1 (Howell C-11) or
    // perpendicular with a common edge (C-14).
    struct Case {
        bool perpendicular;
        double form_factor;
    };
    for (const Case c : {Case{false, 0.199825}, Case{true, 0.200044}}) {
        const Scene scene = TwoSquares(c.perpendicular);
        const SolveRun s = RunSolve(scene, Settings(1e-3, 1e-4), nullptr);
        const double l = s.system->solution().Average(0).Average() / std::numbers::pi;
        INFO((c.perpendicular ? "perpendicular" : "parallel")
             << " links " << s.system->links().size());
        CHECK(l == Approx(0.5 * c.form_factor).epsilon(0.01));
    }
}

TEST_CASE("energy balance: emitted power = absorbed power in a closed scene", "[solver]") {
    // A closed room whose −x wall emits, with a floating block inside: at convergence all
    // emitted power is absorbed somewhere (nothing escapes, no surface has a hidden back).
    Scene scene;
    const auto wall = scene.AddMaterial(test::MakeMaterial("wall", 0.6f));
    const auto lamp = scene.AddMaterial(test::MakeMaterial("lamp", 0.3f, 1.0f));
    test::AddClosedBox(scene, {0, 0, 0}, {4, 3, 5}, wall);
    scene.surfaces[0].material = lamp;
    test::AddBlock(scene, {1.5, 1, 1.5}, {2.5, 2, 3}, wall);
    scene.Finalize();
    const SolveRun s = RunSolve(scene, Settings(3e-3, 1e-4), nullptr);
    REQUIRE(s.result.converged);
    const double emitted = EmittedPower(*s.system), absorbed = AbsorbedPower(*s.system);
    INFO("emitted " << emitted << " absorbed " << absorbed);
    CHECK(absorbed == Approx(emitted).epsilon(0.005));
}

TEST_CASE("Jacobi, Gauss–Seidel and Southwell converge to the same answer", "[solver]") {
    const Scene cornell = BuiltinCornellBox();
    std::vector<std::vector<Rgb>> answers;
    for (SolverKind kind : {SolverKind::Jacobi, SolverKind::GaussSeidel, SolverKind::Southwell}) {
        SolveSettings settings = Settings(2e-3, 1e-4, kind);
        settings.tolerance = 1e-8;
        settings.max_iterations = 5000;
        const SolveRun s = RunSolve(cornell, settings, nullptr);
        CHECK(s.result.converged);
        std::vector<Rgb> per_surface;
        for (std::uint32_t i = 0; i < cornell.surfaces.size(); ++i)
            per_surface.push_back(s.system->solution().Average(i));
        answers.push_back(per_surface);
    }
    // Through the whole pipeline the links follow the solution each refinement pass saw, so
    // they differ slightly between solvers; the per-surface answers still agree closely.
    for (std::size_t k = 1; k < answers.size(); ++k) {
        for (std::size_t i = 0; i < answers[0].size(); ++i) {
            INFO("solver " << k << " surface " << cornell.surfaces[i].name);
            CHECK(answers[k][i].Average() == Approx(answers[0][i].Average()).epsilon(0.02));
        }
    }
    // Identical links: re-solve one system with each iteration scheme, to a tight tolerance.
    SolveSettings settings = Settings(2e-3, 1e-4);
    settings.tolerance = 1e-9;
    settings.max_iterations = 5000;
    SolveRun s = RunSolve(cornell, settings, nullptr);
    std::vector<Rgb> reference;
    for (std::uint32_t i = 0; i < cornell.surfaces.size(); ++i)
        reference.push_back(s.system->solution().Average(i));
    for (SolverKind kind : {SolverKind::GaussSeidel, SolverKind::Southwell}) {
        s.system->ResetToEmission();
        IterationSettings it;
        it.kind = kind;
        it.tolerance = 1e-9;
        it.max_iterations = 5000;
        const IterationResult r = Iterate(*s.system, it, nullptr);
        CHECK(r.outcome == SolveOutcome::Converged);
        for (std::uint32_t i = 0; i < cornell.surfaces.size(); ++i) {
            INFO(ToString(kind) << " surface " << cornell.surfaces[i].name);
            CHECK(s.system->solution().Average(i).Average() ==
                  Approx(reference[i].Average()).epsilon(1e-4).margin(1e-6));
        }
    }
}

TEST_CASE("link form factors obey reciprocity A_r F_rs = A_s F_sr", "[solver]") {
    const Scene cornell = BuiltinCornellBox();
    const SolveRun s = RunSolve(cornell, Settings(2e-3, 1e-4), nullptr);
    const RadiositySystem& sys = *s.system;
    const auto& links = sys.links();
    std::size_t pairs = 0, close = 0;
    double worst = 0;
    for (const Link& l : links.links()) {
        for (const Link& back : links.Into(l.source)) {
            if (back.source != l.receiver) continue;
            const double ar = sys.hierarchy().node(l.receiver).area;
            const double as = sys.hierarchy().node(l.source).area;
            const double f_rs = links.coupling()[l.block], f_sr = links.coupling()[back.block];
            if (f_rs <= 0 || f_sr <= 0 || l.visibility < 1 || back.visibility < 1) continue;
            // Pairs where one element straddles the other's plane have a kinked integrand
            // that the fixed Gauss rule does not resolve; compare the others.
            if (Straddles(sys, l.receiver, l.source) || Straddles(sys, l.source, l.receiver))
                continue;
            const double rel = std::abs(ar * f_rs / (as * f_sr) - 1);
            worst = std::max(worst, rel);
            ++pairs;
            close += rel < 0.02;
        }
    }
    INFO("reciprocal pairs " << pairs << ", worst deviation " << worst);
    REQUIRE(pairs > 100);
    // Lambert's formula is exact per receiver point; the Gauss rule over the receiver leaves
    // a small error that only grows for near, unequal pairs.
    CHECK(double(close) / double(pairs) > 0.99);
    CHECK(worst < 0.05);
}

namespace {
// The furnace (ρ 0.5) solved at ε 1e-2 in one pass, then its link couplings changed by
// `edit` (for tests of the iteration on a broken operator).
template <typename Edit>
SolveRun SolvedFurnaceWithCouplings(Edit&& edit) {
    SolveSettings settings = Settings(1e-2, 1e-2);
    settings.multigrid = 1;
    SolveRun s = RunSolve(Furnace(0.5f, 1.0f), settings, nullptr);
    REQUIRE(s.result.converged);
    std::vector<Link> links = s.system->links().links();
    std::vector<float> coupling = s.system->links().coupling();
    edit(coupling);
    s.system->links().Assign(std::move(links), std::move(coupling), s.system->hierarchy().size());
    return s;
}
}  // namespace

TEST_CASE("an iteration whose changes grow is stopped as diverged", "[solver]") {
    // A furnace (ρ 0.5) whose couplings are scaled by 3: each surface gathers 1.5 times what it
    // sends, the Jacobi operator's spectral radius is 1.5 and every sweep's change is larger
    // than the last, so after kDivergingSweeps of them the iteration stops as diverged (the
    // pipeline turns this into a DivergenceError, exit code 4).
    SolveRun s = SolvedFurnaceWithCouplings([](std::vector<float>& coupling) {
        for (float& k : coupling) k *= 3;
    });
    IterationSettings it;
    it.tolerance = 1e-6;
    it.max_iterations = 200;
    const IterationResult r = Iterate(*s.system, it, nullptr);
    CHECK(r.outcome == SolveOutcome::Diverged);
    CHECK(r.iterations == kDivergingSweeps + 1);
}

TEST_CASE("an iteration whose solution turns non-finite is stopped at once", "[solver]") {
    // One NaN coupling makes its receiver's irradiance NaN, and the push-pull spreads it; the
    // convergence measures are maxima, which would skip it and report convergence, so the
    // iteration checks the solution itself and stops after the first sweep, diverged with an
    // infinite residual (the pipeline names it: a non-finite solution, exit code 4).
    SolveRun s = SolvedFurnaceWithCouplings([](std::vector<float>& coupling) {
        coupling.front() = std::numeric_limits<float>::quiet_NaN();
    });
    IterationSettings it;
    it.tolerance = 1e-6;
    const IterationResult r = Iterate(*s.system, it, nullptr);
    CHECK(r.outcome == SolveOutcome::Diverged);
    CHECK(r.iterations == 1);
    CHECK(std::isinf(r.residual));
}
