// Glossy radiance transport (radiance/glossy_transport.h): closed-form three-patch transfer,
// a glossy furnace (bounds from the directional albedo and power closure), the white furnace
// L = L_e/(1 − a) of a lobe with direction-independent albedo, glossy clusters
// (Ω-links: power closure in a clustered glossy furnace, agreement of clustered and unclustered
// glossy solutions), refused requests.

#include <algorithm>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "basis/basis.h"
#include "bsdf/brdf.h"
#include "bsdf/hemisphere_map.h"
#include "clustering/cluster_transport.h"
#include "pipeline/solve_run.h"
#include "radiance/glossy_transport.h"
#include "scene/loader.h"
#include "scene/scene.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "util/math.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

// A square of side `a` centred at `c` whose front faces along unit `n`.
void AddSquare(Scene& scene, const Vec3& c, const Vec3& n, double a, std::uint32_t material,
               const char* name) {
    const Frame f = Frame::FromNormal(n);
    const double h = a / 2;
    scene.AddPolygon({c - f.s * h - f.t * h, c + f.s * h - f.t * h, c + f.s * h + f.t * h,
                      c - f.s * h + f.t * h},
                     material, name, {"test", 0, {}});
}

// The pipeline's settings of a glossy solve at ε: radiance transport with `glossy`'s
// resolutions and adaptivity, elements down to 1e-3 of the area, `levels` multigrid passes,
// `clustering` ("none" or a cluster transfer), a tight tolerance; seed 0, the refiner's own.
SolveSettings GlossySolveSettings(double eps, ErrorNorm norm, int levels = 1,
                                  const char* clustering = "none",
                                  const GlossySettings& glossy = {}) {
    SolveSettings s;
    s.seed = 0;
    s.norm = norm;
    s.eps = eps;
    s.min_area = 1e-3;
    s.tolerance = 1e-7;
    s.max_iterations = 500;
    s.multigrid = std::uint64_t(levels);
    ApplySetting(s, *FindSetting("clustering"), clustering, "clustering");
    s.transport = TransportMode::Radiance;
    s.glossy = glossy;
    s.directions = glossy.adaptive ? DirectionMode::Adaptive : DirectionMode::Uniform;
    return s;
}

SolveRun Solve(const Scene& scene, double eps, ErrorNorm norm, int levels = 1,
               const char* clustering = "none", const GlossySettings& glossy = {}) {
    return RunSolve(scene, GlossySolveSettings(eps, norm, levels, clustering, glossy), nullptr);
}

// Power balance of a solve in a closed scene: per input surface the irradiance it gathered,
// H = (B − B_e)/ρ_d from its diffuse radiosity (this counts light from every link kind,
// clusters included), against what it sends out, B + ∫L_g cosθ dω; Σ A·H and Σ A·(B + G).
struct PowerBalance {
    double incident = 0, outgoing = 0, glossy = 0;
};
PowerBalance Balance(const SolveRun& s) {
    const RadiositySystem& sys = *s.system;
    const Hierarchy& h = sys.hierarchy();
    PowerBalance p;
    for (std::uint32_t i = 0; i < h.surface_count(); ++i) {
        const double b = sys.solution().Bc(i, 0)[0], be = sys.EmittedRadiosity(i)[0];
        const double g = s.glossy->ReflectedRadiosity(sys, i)[0];
        p.incident += h.node(i).area * (b - be) / sys.Reflectance(i)[0];
        p.outgoing += h.node(i).area * (b + g);
        p.glossy += h.node(i).area * g;
    }
    return p;
}

}  // namespace

TEST_CASE("glossy: three-patch transfer against the midpoint closed form", "[glossy]") {
    // Christensen et al. §8.1: a small emitter E lights a small glossy patch G, which reflects
    // toward a small diffuse patch D placed in the mirror direction; D sees E only at grazing
    // angles from behind its plane (no direct light). For patches small against their
    // distances the radiances follow from the midpoint approximation:
    //   H_G = L_e A_E cosθ_E cosθ_G / r²_EG,  L_G(→D) = f_G(ω_E, ω_D) H_G,
    //   H_D = L_G A_G cosθ'_G cosθ_D / r²_GD,  B_D = ρ_D H_D.
    // The solver represents L_G per direction bin as the bin's average (its Haar projection),
    // so the sharp value is compared with the same closed form projected onto the bin that
    // holds ω_D: L̄_G = H_G · (1/Ω_bin) ∫_bin f(ω_E, ω) dω, tolerance 3% (sides 0.1 at
    // distances 0.7 and 1.4: the spread of directions over the patches costs about 1–2%). The
    // unprojected midpoint value is checked within 8%: here ω_D lies on a bin boundary, so the
    // bin average sits half a bin (π/64 per axis) off the lobe's peak, which for cosⁿ with
    // n = 10 lowers it by about n·δ²/2·(2/3) ≈ 3%, plus the patches' spread.
    Scene scene;
    Material emitter = test::MakeMaterial("emitter", 0, 1000);
    Material glossy = test::MakeMaterial("glossy", 0);
    glossy.phong = PhongLobe{Rgb(0.8f), 10.0f};
    Material diffuse = test::MakeMaterial("diffuse", 0.5f);
    const std::uint32_t me = scene.AddMaterial(emitter), mg = scene.AddMaterial(glossy),
                        md = scene.AddMaterial(diffuse);
    const Vec3 pe{-0.5, 0, 0.5}, pg{0, 0, 0}, pd{1, 0, 1};
    const double a = 0.1;
    AddSquare(scene, pe, {0, 0, -1}, a, me, "E");
    AddSquare(scene, pg, {0, 0, 1}, a, mg, "G");
    AddSquare(scene, pd, Normalize(Vec3(-1, 0, -1)), a, md, "D");
    scene.Finalize();

    const double area = a * a;
    const Vec3 to_e = pe - pg, to_d = pd - pg;
    const double cos_e = Dot(Normalize(-to_e), Vec3(0, 0, -1));
    const double cos_g = Normalize(to_e).z, cos_g2 = Normalize(to_d).z;
    const double cos_d = Dot(Normalize(-to_d), Normalize(Vec3(-1, 0, -1)));
    const double h_g = 1000 * area * cos_e * cos_g / LengthSquared(to_e);
    const Brdf brdf = Brdf::FromMaterial(scene.materials[mg]);
    const double f = brdf.EvaluateGlossy(Normalize(to_e), Normalize(to_d)).Average();
    const double l_g = f * h_g;
    const double h_d = l_g * area * cos_g2 * cos_d / LengthSquared(to_d);
    const double b_d = 0.5 * h_d;

    // The transfer is checked on the full directional grid (uniform) and with adaptive cells
    // at the fine ε, where G's cell toward D must have split down to the bin. Adaptive cells at
    // ε = 1 are not asserted: they stay 4 × 4, as ε allows, and D receives G's cell, the lobe
    // averaged over 16 bins, not the bin's value (G's own OutgoingRadiance() of a leaf is still
    // the exact full-grid value).
    struct Case {
        double eps;
        bool adaptive;
    };
    for (const Case c : {Case{1.0, false}, Case{1e-4, false}, Case{1e-4, true}}) {
        const double eps = c.eps;
        GlossySettings gs;
        gs.adaptive = c.adaptive;
        SolveRun s = Solve(scene, eps, ErrorNorm::Radiance, 1, "none", gs);
        const Rgb lg = s.glossy->OutgoingRadiance(*s.system, 1, Normalize(to_d));
        const double bd = s.system->solution().Average(2).Average();
        // The bin of ω_D and the lobe averaged over it (16 × 16 midpoint rule with the map's
        // Jacobian).
        const int n = s.glossy->Resolution(1), bin = s.glossy->Bin(1, Normalize(to_d));
        REQUIRE(bin >= 0);
        double fw = 0, w = 0;
        for (int j = 0; j < 16; ++j) {
            for (int i = 0; i < 16; ++i) {
                const Vec2 uv{(bin % n + (i + 0.5) / 16) / n, (bin / n + (j + 0.5) / 16) / n};
                const double dw = UnitSquareToHemisphereJacobian(uv);
                fw +=
                    dw * brdf.EvaluateGlossy(Normalize(to_e), UnitSquareToHemisphere(uv)).Average();
                w += dw;
            }
        }
        const double l_g_bin = fw / w * h_g;
        const double b_d_bin = b_d * l_g_bin / l_g;
        // Refined links integrate over the patches, so the refined solution is compared with
        // the bin-projected radiance averaged over G with E integrated exactly (8 × 8 points on
        // each patch and in the bin): L̄ = (1/A_G)(1/Ω)∫_G∫_bin∫_E f L_e cos cos / r².
        double exact = 0;
        {
            const Polygon g = scene.surfaces[1].shape, e = scene.surfaces[0].shape;
            double sum = 0, wsum = 0;
            for (int gj = 0; gj < 8; ++gj) {
                for (int gi = 0; gi < 8; ++gi) {
                    const Vec3 y = g.At((gi + 0.5) / 8, (gj + 0.5) / 8);
                    for (int bj = 0; bj < 8; ++bj) {
                        for (int bi = 0; bi < 8; ++bi) {
                            const Vec2 uv{(bin % n + (bi + 0.5) / 8) / n,
                                          (bin / n + (bj + 0.5) / 8) / n};
                            const double dw = UnitSquareToHemisphereJacobian(uv);
                            const Vec3 wo = UnitSquareToHemisphere(uv);
                            double h = 0;
                            for (int ej = 0; ej < 8; ++ej) {
                                for (int ei = 0; ei < 8; ++ei) {
                                    const Vec3 x = e.At((ei + 0.5) / 8, (ej + 0.5) / 8);
                                    const Vec3 d = x - y;
                                    const double r2 = LengthSquared(d);
                                    const Vec3 wi = d / std::sqrt(r2);
                                    h += brdf.EvaluateGlossy(wi, wo).Average() * wi.z *
                                         Dot(-wi, Vec3(0, 0, -1)) / r2 * area / 64;
                                }
                            }
                            sum += dw * h * 1000;
                            wsum += dw;
                        }
                    }
                }
            }
            exact = sum / wsum;
        }
        const double expected_l = eps >= 1 ? l_g_bin : exact;
        const double expected_b = b_d_bin * expected_l / l_g_bin;
        INFO((c.adaptive ? "adaptive" : "uniform")
             << ", cells on G " << s.glossy->CellCount(1) << " of " << n * n
             << ", bins in the cell toward D "
             << s.glossy->CellBins(*s.system, 1, Normalize(to_d)));
        if (c.adaptive && eps < 1) {
            CHECK(s.glossy->CellBins(*s.system, 1, Normalize(to_d)) == 1);
            CHECK(s.glossy->CellCount(1) < std::size_t(n * n));
        }
        INFO("eps " << eps << ": L_G " << lg.Average() << " vs " << l_g_bin << " (bin), " << l_g
                    << " (midpoint); B_D " << bd << " vs " << b_d_bin << " (bin), " << b_d
                    << " (midpoint); links " << s.system->links().size());
        INFO("integrated over the patches: L_G " << exact << ", B_D " << expected_b);
        CHECK(lg.Average() == Approx(expected_l).epsilon(0.03));
        CHECK(bd == Approx(expected_b).epsilon(0.03));
        CHECK(lg.Average() == Approx(l_g).epsilon(0.08));
        CHECK(bd == Approx(b_d).epsilon(0.08));
        // Nothing lights D directly: without G's lobe it would be black.
        CHECK(s.glossy->IsGlossy(1));
        CHECK_FALSE(s.glossy->IsGlossy(2));
    }
}

TEST_CASE("glossy: directional cells split at the highlight within the truncation bound",
          "[glossy]") {
    // A small emitter lights a sharp Phong square (K_s 0.8, n 200) from 45°; nothing else
    // reflects, so G's full-grid radiance is the same whether its cells adapt or not, and the
    // adaptive solution must be that function's Haar projection on its cells: (1) the
    // ∫cosθ dω-weighted cell means keep G's reflected power exactly (float rounding only);
    // (2) a cell stops splitting once π·max|L − L̄| · A_G / P_e ≤ ε (the power norm), so in every
    // direction |L_adaptive − L_uniform| ≤ ε P_e / (π A_G) at G's root; (3) the highlight's cell
    // is a single bin while the cells far from the lobe stay coarse, and most of the grid
    // is saved.
    Scene scene;
    Material emitter = test::MakeMaterial("emitter", 0, 1000);
    Material glossy = test::MakeMaterial("glossy", 0);
    glossy.phong = PhongLobe{Rgb(0.8f), 200.0f};
    const std::uint32_t me = scene.AddMaterial(emitter), mg = scene.AddMaterial(glossy);
    AddSquare(scene, {-0.5, 0, 0.5}, Normalize(Vec3(1, 0, -1)), 0.1, me, "E");
    AddSquare(scene, {0, 0, 0}, {0, 0, 1}, 0.5, mg, "G");
    scene.Finalize();
    constexpr double kEps = 1e-3;
    GlossySettings uniform_settings;
    uniform_settings.adaptive = false;
    SolveRun adaptive = Solve(scene, kEps, ErrorNorm::Power);
    SolveRun uniform = Solve(scene, kEps, ErrorNorm::Power, 1, "none", uniform_settings);
    const RadiositySystem& sa = *adaptive.system;
    const RadiositySystem& su = *uniform.system;
    REQUIRE(adaptive.result.converged);
    REQUIRE(uniform.result.converged);
    const int n = adaptive.glossy->Resolution(1);
    const std::size_t cells = adaptive.glossy->CellCount(1);
    const double power_a = adaptive.glossy->ReflectedRadiosity(sa, 1).Average();
    const double power_u = uniform.glossy->ReflectedRadiosity(su, 1).Average();
    const double bound = kEps * sa.EmittedPower() / (kPi * sa.hierarchy().node(1).area);
    double worst = 0, peak = 0;
    for (int j = 0; j < 64; ++j) {
        for (int i = 0; i < 64; ++i) {
            const Vec3 w = UnitSquareToHemisphere({(i + 0.5) / 64, (j + 0.5) / 64});
            const double la = adaptive.glossy->CellRadiance(sa, 1, w).Average();
            const double lu = uniform.glossy->OutgoingRadiance(su, 1, w).Average();
            worst = std::max(worst, std::abs(la - lu));
            peak = std::max(peak, lu);
        }
    }
    const Vec3 mirror = Normalize(Vec3(0.5, 0, 0.5)), away = Normalize(Vec3(-0.3, 0.3, 0.9));
    INFO("grid " << n << "², cells on G " << cells << ", reflected " << power_a << " vs " << power_u
                 << ", largest difference " << worst << " (bound " << bound << ", peak " << peak
                 << "), cell bins at the mirror direction "
                 << adaptive.glossy->CellBins(sa, 1, mirror) << ", away "
                 << adaptive.glossy->CellBins(sa, 1, away));
    REQUIRE(sa.links().size() == su.links().size());
    CHECK(power_a == Approx(power_u).epsilon(1e-5));
    CHECK(worst <= bound);
    CHECK(bound < 0.01 * peak);  // the bound is tight enough to mean something here
    CHECK(adaptive.glossy->CellBins(sa, 1, mirror) == 1);
    CHECK(adaptive.glossy->CellBins(sa, 1, away) >= 16);
    CHECK(cells < std::size_t(n * n) / 4);
}

TEST_CASE("glossy: furnace bounds and power closure", "[glossy]") {
    // A closed unit box whose walls all emit L_e = 1 and reflect with ρ_d = 0.3 plus a Phong
    // lobe K_s = 0.5, n = 8. The exact outgoing radiance satisfies L = L_e + ∫ f L cos dω, so
    // with a(ω) the directional albedo, a_min ≤ a ≤ a_max, induction on the Neumann series
    // gives L_e/(1 − a_min) ≤ L(x, ω) ≤ L_e/(1 − a_max) everywhere. The directional albedo is
    // not constant for Phong (K_s at normal incidence, less toward grazing), so this is a
    // bracket, not an equality; the discrete solution is checked against it with a 2% margin
    // for the directional bins. Independently, the box is closed: every watt leaving a wall
    // lands on a wall, so Σ A·H (gathered irradiance) equals Σ A·(B + ∫L_g cosθ dω) (diffuse
    // plus glossy radiosity). A glossy part that was reflected but not transported (or
    // transported twice) breaks the balance by its share, asserted to be over a fifth of the
    // outgoing power. Tolerance 1.5% (the links' form-factor quadrature).
    Scene scene;
    Material wall = test::MakeMaterial("wall", 0.3f, 1.0f);
    wall.phong = PhongLobe{Rgb(0.5f), 8.0f};
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, scene.AddMaterial(wall));
    scene.Finalize();

    const Brdf brdf = Brdf::FromMaterial(scene.materials[0]);
    double a_min = 1, a_max = 0;
    for (int k = 0; k <= 18; ++k) {
        const double theta = std::min(89.0, 5.0 * k) * kPi / 180;
        const AlbedoEstimate e = brdf.EstimateDirectionalAlbedo(
            {std::sin(theta), 0, std::cos(theta)}, 200000, 11 + std::uint64_t(k));
        a_min = std::min(a_min, double(e.mean.Average() - 4 * e.standard_error.Average()));
        a_max = std::max(a_max, double(e.mean.Average() + 4 * e.standard_error.Average()));
    }
    REQUIRE(a_max < 0.81);
    const double lo = 1 / (1 - a_min), hi = 1 / (1 - a_max);

    // On the full directional grid at a coarse ε, and with adaptive cells at an ε where they
    // split. Cells that stay 4 × 4 (as at ε = 0.05) break the closure beyond the tolerance: a
    // link reads its source's cell at one direction, so piecewise-constant cells meet
    // point-sampled link directions; the mismatch shrinks as the cells split with finer ε.
    struct Case {
        double eps;
        bool adaptive;
    };
    for (const Case c : {Case{0.05, false}, Case{0.02, true}}) {
        GlossySettings gs;
        gs.adaptive = c.adaptive;
        SolveRun s = Solve(scene, c.eps, ErrorNorm::Power, 1, "none", gs);
        INFO((c.adaptive ? "adaptive" : "uniform")
             << " directions, eps " << c.eps << ", " << s.glossy->cell_count() << " cells");
        REQUIRE(s.result.converged);
        const RadiositySystem& sys = *s.system;
        const Hierarchy& h = sys.hierarchy();
        double worst_low = 1e30, worst_high = 0;
        for (NodeId n = 0; n < h.size(); ++n) {
            if (!h.node(n).IsLeaf()) continue;
            const double diffuse = sys.solution().Average(n).Average() / kPi;
            // Sample the directional part on a grid of directions over the hemisphere.
            const Vec3 normal(h.shape(n).normal);
            const Frame frame = Frame::FromNormal(normal);
            for (int j = 0; j < 8; ++j) {
                for (int i = 0; i < 8; ++i) {
                    const Vec3 w =
                        frame.FromLocal(UnitSquareToHemisphere({(i + 0.5) / 8, (j + 0.5) / 8}));
                    const double l = diffuse + s.glossy->OutgoingRadiance(sys, n, w).Average();
                    worst_low = std::min(worst_low, l);
                    worst_high = std::max(worst_high, l);
                }
            }
        }
        INFO("bracket [" << lo << ", " << hi << "], solution [" << worst_low << ", " << worst_high
                         << "], links " << sys.links().size());
        CHECK(worst_low >= lo * 0.98);
        CHECK(worst_high <= hi * 1.02);
        // The lobe matters: the solution must spread well above the diffuse-only value 1/(1−0.3).
        CHECK(worst_high > 1.2 / 0.7);

        double incident = 0, outgoing = 0, glossy_part = 0;
        for (NodeId n = 0; n < h.size(); ++n)
            incident += h.node(n).area * sys.solution().Ec(n, 0)[0];
        for (std::uint32_t i = 0; i < h.surface_count(); ++i) {
            const double g = s.glossy->ReflectedRadiosity(sys, i)[0];
            outgoing += h.node(i).area * (sys.solution().Bc(i, 0)[0] + g);
            glossy_part += h.node(i).area * g;
        }
        INFO("incident " << incident << ", outgoing " << outgoing << ", glossy " << glossy_part);
        CHECK(glossy_part > 0.2 * outgoing);
        CHECK(incident == Approx(outgoing).epsilon(0.015));
    }
}

TEST_CASE("glossy: white furnace L = L_e / (1 − a) with a direction-independent albedo",
          "[glossy][slow]") {
    // A closed unit box whose walls all emit L_e = 1 and reflect with ρ_d = 0.3 plus the
    // constant-albedo lobe ρ_g = 0.5, f_g = ρ_g (1 − wi_t·wo_t)/π (bsdf/brdf.h). Its albedo is
    // a = 0.8 toward every direction, so L = L_e + a L has the uniform solution
    //     L = L_e / (1 − a) = 5   at every point and toward every direction,
    // split into the diffuse part B/π = L_e + ρ_d L = 2.5 and the glossy part ρ_g L = 2.5:
    // uniform although the lobe is not (it doubles toward grazing mirror directions and
    // vanishes toward grazing retro-reflection), so the directional tables must reflect a
    // uniform incident field uniformly. Dropping the glossy transfer would give 1/(1 − 0.3) =
    // 1.43 instead of 5; a directional bias of the tables shows as spread over directions.
    // At ε 0.002 (radiance norm), over every leaf and every bin centre, on the 8 × 8 grid (the
    // lobe's own resolution, uniform and adaptive) and on a 16 × 16 grid: L within 1.5% and the
    // glossy part within 2.5% of exact, both with an area RMS below 0.5%, and one leaf's
    // directions spread by less than 4%. The 16 × 16 grid fails these if the tables drop the
    // small entries toward the grazing corner bins (each row keeps every entry above 1% of its
    // largest, radiance/brdf_table.h); an element oracle that ignores the glossy part of a
    // link's light leaves L outside the 1.5% bound.
    Scene scene;
    Material wall = test::MakeMaterial("wall", 0.3f, 1.0f);
    wall.constant_albedo = ConstantAlbedoLobe{Rgb(0.5f)};
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, scene.AddMaterial(wall));
    scene.Finalize();
    const double expected = 1 / (1 - 0.8);
    struct Case {
        bool adaptive;
        int resolution;
    };
    for (const Case c : {Case{false, 8}, Case{true, 8}, Case{false, 16}}) {
        const bool adaptive = c.adaptive;
        GlossySettings gs;
        gs.adaptive = adaptive;
        gs.min_resolution = gs.max_resolution = c.resolution;
        SolveRun s = Solve(scene, 0.002, ErrorNorm::Radiance, 1, "none", gs);
        REQUIRE(s.result.converged);
        const RadiositySystem& sys = *s.system;
        const Hierarchy& h = sys.hierarchy();
        double lo = 1e30, hi = 0, glossy_lo = 1e30, glossy_hi = 0;
        double sq = 0, area = 0, spread = 0, glossy_sq = 0;
        std::size_t leaves = 0;
        for (NodeId n = 0; n < h.size(); ++n) {
            if (!h.node(n).IsLeaf()) continue;
            ++leaves;
            const double diffuse = sys.solution().Average(n).Average() / kPi;
            const Frame frame = Frame::FromNormal(Vec3(h.shape(n).normal));
            const int res = c.resolution;  // every bin centre of the surface's grid
            double leaf_lo = 1e30, leaf_hi = 0;
            for (int j = 0; j < res; ++j)
                for (int i = 0; i < res; ++i) {
                    const Vec3 w =
                        frame.FromLocal(UnitSquareToHemisphere({(i + 0.5) / res, (j + 0.5) / res}));
                    const double g = s.glossy->OutgoingRadiance(sys, n, w).Average();
                    lo = std::min(lo, diffuse + g);
                    hi = std::max(hi, diffuse + g);
                    glossy_lo = std::min(glossy_lo, g);
                    glossy_hi = std::max(glossy_hi, g);
                    leaf_lo = std::min(leaf_lo, g);
                    leaf_hi = std::max(leaf_hi, g);
                    const double d = (diffuse + g) / expected - 1;
                    sq += h.node(n).area * d * d / (res * res);
                    const double dg = g / (0.5 * expected) - 1;
                    glossy_sq += h.node(n).area * dg * dg / (res * res);
                }
            area += h.node(n).area;
            spread = std::max(spread, (leaf_hi - leaf_lo) / (0.5 * expected));
        }
        const double rms = std::sqrt(sq / area), glossy_rms = std::sqrt(glossy_sq / area);
        WARN("constant-albedo furnace, "
             << (adaptive ? "adaptive" : "uniform") << " directions on " << c.resolution
             << "²: " << leaves << " leaves, " << s.glossy->cell_count() << " cells, "
             << sys.links().size() << " links, L in [" << lo << ", " << hi << "] rms " << rms
             << ", glossy part in [" << glossy_lo << ", " << glossy_hi << "] rms " << glossy_rms
             << " (exact " << expected << ", " << 0.5 * expected
             << "), largest spread over one leaf's directions " << spread);
        CHECK(lo >= expected * 0.985);
        CHECK(hi <= expected * 1.015);
        CHECK(glossy_lo >= 0.5 * expected * 0.975);
        CHECK(glossy_hi <= 0.5 * expected * 1.025);
        CHECK(rms < 0.005);
        CHECK(glossy_rms < 0.005);
        CHECK(spread < 0.04);
    }
}

TEST_CASE("glossy: ε buys a glossy furnace the links of a diffuse one as bright",
          "[glossy][slow]") {
    // The white furnace above (ρ_d 0.3 + a constant-albedo lobe 0.5, L = 5 everywhere) and a
    // diffuse one with ρ 0.8 have the same light on every link and the same reflected power:
    // the element oracle must weigh their links alike, ρ_r · (what the source sends toward r),
    // with the glossy receiver's lobe albedo added to ρ_d and the glossy source's radiance
    // toward the receiver added to B (RadiositySystem::LinkBrightness()), and the glossy oracle
    // only adds to that. So at one ε the glossy solve needs at least the diffuse one's links
    // (asserted with 5% slack). An oracle weighing only ρ_d and B gives the glossy furnace far
    // fewer links and fails.
    auto furnace = [](bool glossy) {
        Scene scene;
        Material wall = test::MakeMaterial("wall", glossy ? 0.3f : 0.8f, 1.0f);
        if (glossy) wall.constant_albedo = ConstantAlbedoLobe{Rgb(0.5f)};
        test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, scene.AddMaterial(wall));
        scene.Finalize();
        return scene;
    };
    const Scene glossy_scene = furnace(true), diffuse_scene = furnace(false);
    const SolveRun glossy = Solve(glossy_scene, 0.005, ErrorNorm::Radiance);
    SolveSettings same = GlossySolveSettings(0.005, ErrorNorm::Radiance);
    same.transport = TransportMode::Radiosity;
    const SolveRun diffuse = RunSolve(diffuse_scene, same, nullptr);
    REQUIRE(diffuse.result.converged);
    REQUIRE(glossy.result.converged);
    const std::size_t glossy_links = glossy.system->links().size();
    const std::size_t diffuse_links = diffuse.system->links().size();
    WARN("furnaces at eps 0.005: " << glossy_links << " glossy links, " << diffuse_links
                                   << " diffuse links");
    CHECK(double(glossy_links) >= 0.95 * double(diffuse_links));
}

TEST_CASE("glossy clusters: Ω-links keep a clustered glossy furnace in balance", "[glossy]") {
    // A closed room of 216 wall patches (6 × 6 per wall), every one emitting L_e = 1 and
    // reflecting ρ_d = 0.3 plus a Phong lobe K_s = 0.5, n = 8, solved with oriented clusters at
    // a coarse ε, so a good share of the exchanges stay on cluster links (Ω-links). The room
    // is closed: every watt a wall sends lands on a wall, so Σ A·H = Σ A·(B + G) (see
    // Balance). A cluster link that carried only the diffuse B of its source, or whose glossy
    // receivers reflected its light diffusely only, would break the balance by the glossy
    // share of the light those links carry (over a fifth of all light is glossy, asserted).
    // Tolerance 2%: the oriented cluster transfer's own accuracy (the diffuse clustered furnace is
    // held to 1%) plus the directional bins. The leaves must also stay inside the furnace
    // bracket L_e/(1 − a_min) … L_e/(1 − a_max) (a_min ≥ 0.3 from ρ_d alone; a_max ≤ 0.81,
    // checked on the single box above), with the same 2% margin.
    Scene base;
    Material wall = test::MakeMaterial("wall", 0.3f, 1.0f);
    wall.phong = PhongLobe{Rgb(0.5f), 8.0f};
    const auto mat = base.AddMaterial(wall);
    Scene scene = test::GridRoom(6, 0, mat, mat, std::move(base), 5);
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 216);
    SolveRun s = Solve(scene, 0.5, ErrorNorm::Power, 1, "oriented");
    REQUIRE(s.result.converged);
    const LinkStore& links = s.system->links();
    const std::size_t cluster_links = links.CountKind(LinkKind::Cluster);
    const PowerBalance p = Balance(s);
    INFO(links.size() << " links, " << cluster_links << " cluster links, "
                      << s.glossy->cluster_table_count() << " cluster tables; incident "
                      << p.incident << ", outgoing " << p.outgoing << ", glossy " << p.glossy);
    CHECK(cluster_links * 20 > links.size());
    CHECK(s.glossy->cluster_table_count() > 0);
    CHECK(p.glossy > 0.2 * p.outgoing);
    CHECK(p.incident == Approx(p.outgoing).epsilon(0.02));
    const RadiositySystem& sys = *s.system;
    const Hierarchy& h = sys.hierarchy();
    double low = 1e30, high = 0;
    for (NodeId n = 0; n < h.size(); ++n) {
        if (!h.IsElement(n) || !h.node(n).IsLeaf()) continue;
        const double diffuse = sys.solution().Average(n).Average() / kPi;
        const Frame frame = Frame::FromNormal(Vec3(h.shape(n).normal));
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) {
                const Vec3 w =
                    frame.FromLocal(UnitSquareToHemisphere({(i + 0.5) / 4, (j + 0.5) / 4}));
                const double l = diffuse + s.glossy->OutgoingRadiance(sys, n, w).Average();
                low = std::min(low, l);
                high = std::max(high, l);
            }
    }
    INFO("solution [" << low << ", " << high << "]");
    CHECK(low >= 0.98 / (1 - 0.3));
    CHECK(high <= 1.02 / (1 - 0.81));
}

TEST_CASE("glossy clusters: clustered and unclustered glossy solutions agree", "[glossy][slow]") {
    // A closed room of 216 patches (6 × 6 per wall) lit by four ceiling patches, with a Phong
    // floor (ρ_d 0.2, K_s 0.6, n 30) and a Ward-glossy wall (ρ_d 0.3, ρ_s 0.3, α 0.15): glossy
    // receivers and glossy sources at both ends of cluster links. The room is convex, so the
    // two solves differ only by the transfer of the links, not by visibility estimates. The
    // clustered solve starts from the root's self-link instead of all k² pairs; the cluster
    // oracle (with the glossy receivers' peak reflectance) keeps a cluster link only where its
    // transfer is bounded below ε, here links between far corners of the room.
    // Every surface's outgoing power (diffuse B plus glossy ∫L_g cosθ dω) and the radiance a
    // camera looking along (0, −1, −1)/√2 sees (B/π + L_g toward it) must match the
    // unclustered solve within 2%, the bound the diffuse clustered-vs-unclustered test holds.
    // (That the cluster links carry the glossy part is checked by the furnace's balance
    // above, where far more light stays on clusters.)
    Scene base;
    Material wall = test::MakeMaterial("wall", 0.6f);
    Material floor = test::MakeMaterial("floor", 0.2f);
    floor.phong = PhongLobe{Rgb(0.6f), 30.0f};
    Material shiny = test::MakeMaterial("shiny", 0.3f);
    shiny.ward = WardLobe{Rgb(0.3f), 0.15f, 0.15f, {0, 1, 0}};
    const auto mw = base.AddMaterial(wall);
    Scene scene = test::GridRoom(6, 0, mw, mw, std::move(base), 9);
    const auto mf = scene.AddMaterial(floor), ms = scene.AddMaterial(shiny);
    const auto light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 10.0f));
    for (Surface& surface : scene.surfaces) {
        const std::string name = surface.name.str();
        if (name == "y1_14" || name == "y1_15" || name == "y1_20" || name == "y1_21")
            surface.material = light;
        if (name.rfind("y0_", 0) == 0) surface.material = mf;
        if (name.rfind("x0_", 0) == 0) surface.material = ms;
    }
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 216);
    const double eps = 2e-3;
    // The reference keeps the full directional grid; with clusters the surface roots keep it
    // too (their radiance feeds the cluster tables), so the radiance each surface shows the
    // camera is compared without the adaptive cells' truncation on either side.
    GlossySettings full;
    full.adaptive = false;
    SolveRun reference = Solve(scene, eps, ErrorNorm::Radiance, 2, "none", full);
    SolveRun clustered = Solve(scene, eps, ErrorNorm::Radiance, 2, "oriented");
    REQUIRE(reference.result.converged);
    REQUIRE(clustered.result.converged);
    const Vec3 eye = Normalize(Vec3{0, 1, 1});  // direction from a surface toward the camera
    double worst_power = 0, worst_view = 0;
    std::string worst_name;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        if (scene.materials[scene.surfaces[i].material].emission.Max() > 0) continue;
        auto power = [&](const SolveRun& s) {
            return s.system->solution().Average(i).Average() +
                   s.glossy->ReflectedRadiosity(*s.system, i).Average();
        };
        const double d = std::abs(power(clustered) / power(reference) - 1);
        if (d > worst_power) worst_power = d, worst_name = scene.surfaces[i].name.str();
        if (Dot(scene.surfaces[i].normal, eye) <= 0) continue;
        auto seen = [&](const SolveRun& s) {
            return s.system->solution().Average(i).Average() / kPi +
                   s.glossy->OutgoingRadiance(*s.system, i, eye).Average();
        };
        worst_view = std::max(worst_view, std::abs(seen(clustered) / seen(reference) - 1));
    }
    const LinkStore& cl = clustered.system->links();
    WARN("glossy room: clustered " << cl.size() << " links (" << cl.CountKind(LinkKind::Cluster)
                                   << " cluster, " << clustered.glossy->cluster_table_count()
                                   << " tables) vs " << reference.system->links().size()
                                   << " unclustered; worst power " << worst_power << " ("
                                   << worst_name << "), worst seen radiance " << worst_view);
    CHECK(cl.CountKind(LinkKind::Cluster) > 0);
    CHECK(clustered.glossy->cluster_table_count() > 0);
    CHECK(worst_power < 0.02);
    CHECK(worst_view < 0.02);
}

TEST_CASE("glossy: refused requests", "[glossy]") {
    Scene scene;
    Material wall = test::MakeMaterial("wall", 0.5f, 1.0f);
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, scene.AddMaterial(wall));
    scene.Finalize();
    {
        RadiositySystem sys(scene, MakeBasis("haar"));
        CHECK_THROWS_AS(GlossyTransport::Attach(sys), SettingsError);  // nothing glossy
    }
    Scene shiny;
    Material m = test::MakeMaterial("shiny", 0.2f, 1.0f);
    m.ward = WardLobe{Rgb(0.5f), 0.2f, 0.2f, {1, 0, 0}};
    test::AddClosedBox(shiny, {0, 0, 0}, {1, 1, 1}, shiny.AddMaterial(m));
    shiny.Finalize();
    {
        RadiositySystem sys(shiny, MakeBasis("m2"));
        CHECK_THROWS_AS(GlossyTransport::Attach(sys), SettingsError);  // not haar
    }
    {
        RadiositySystem sys(shiny, MakeBasis("haar"));
        sys.hierarchy().Subdivide(0);
        CHECK_THROWS_AS(GlossyTransport::Attach(sys), SettingsError);  // after subdivision
    }
    {
        RadiositySystem sys(shiny, MakeBasis("haar"));
        GlossySettings bad;
        bad.cluster_resolution = 12;  // not a power of two
        CHECK_THROWS_AS(GlossyTransport::Attach(sys, bad), SettingsError);
        bad.cluster_resolution = 128;  // above 64
        CHECK_THROWS_AS(GlossyTransport::Attach(sys, bad), SettingsError);
        GlossySettings bad_start;
        bad_start.start_resolution = 3;  // not a power of two
        CHECK_THROWS_AS(GlossyTransport::Attach(sys, bad_start), SettingsError);
        bad_start.start_resolution = 128;  // above 64
        CHECK_THROWS_AS(GlossyTransport::Attach(sys, bad_start), SettingsError);
    }
    {
        // A second glossy transport (same link kind) and a second clustering are refused.
        RadiositySystem sys(shiny, MakeBasis("haar"));
        GlossyTransport::Attach(sys);
        CHECK_THROWS_AS(GlossyTransport::Attach(sys), SettingsError);
        RadiositySystem clustered(shiny, MakeBasis("haar"));
        ClusterTransport::Attach(clustered, ClusterSettings{}, nullptr);
        CHECK_THROWS_AS(ClusterTransport::Attach(clustered, ClusterSettings{}, nullptr),
                        SettingsError);
    }
    {
        // A flatland scene is refused before its materials are looked at.
        const Scene flat = LoadScene(std::string(WAVELUX_SOURCE_DIR) + "/scenes/flatland_box.json");
        RadiositySystem sys(flat, MakeBasis("haar"));
        CHECK_THROWS_AS(GlossyTransport::Attach(sys), SettingsError);
    }
    {
        RadiositySystem sys(shiny, MakeBasis("haar"));
        GlossySettings bad;
        bad.max_resolution = 12;
        CHECK_THROWS_AS(GlossyTransport::Attach(sys, bad), SettingsError);
    }
}

TEST_CASE("glossy: a sharp lobe keeps a closed box's power balance", "[glossy]") {
    // The closed unit box of the furnace above, with a Ward lobe ρ_s = 0.5, α = 0.01 instead:
    // far narrower than the finest directional grid resolves (bsdf/lobe_resolution.h). Every
    // watt leaving a wall lands on a wall, so the gathered power Σ A·H equals the sent
    // Σ A·(B + G). Links from a sharp source read its radiance over the receiver's extent;
    // read at one direction, a receiver would get that direction's radiance over all of its
    // extent, and the balance fails. Tolerance 3% (the links' form-factor quadrature and the
    // block reads). The walls' exitance B + G lies within π L_e / (1 − a) over the albedo's
    // range, a ∈ [0.3, 0.8] (Ward's narrow lobe reflects about ρ_s cosθ), widened by 3%.
    Scene scene;
    Material wall = test::MakeMaterial("wall", 0.3f, 1.0f);
    wall.ward = WardLobe{Rgb(0.5f), 0.01f, 0.01f, {1, 0, 0}};
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, scene.AddMaterial(wall));
    scene.Finalize();
    SolveRun s = Solve(scene, 0.02, ErrorNorm::Power, 2);
    REQUIRE(s.result.converged);
    REQUIRE(s.glossy->IsSharp(0));
    const PowerBalance p = Balance(s);
    INFO("incident " << p.incident << ", outgoing " << p.outgoing << ", glossy " << p.glossy
                     << ", links " << s.system->links().size());
    CHECK(p.glossy > 0.2 * p.outgoing);
    CHECK(p.incident == Approx(p.outgoing).epsilon(0.03));
    const double exitance = p.outgoing / (6 * kPi);  // six unit walls, in units of π L_e
    INFO("exitance " << exitance << " π L_e");
    CHECK(exitance >= 0.97 / (1 - 0.3));
    CHECK(exitance <= 1.03 / (1 - 0.8));
}

}  // namespace wavelux
