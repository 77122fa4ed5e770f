// The BRDFs (lib/bsdf/brdf.h): reciprocity, energy bounds, closed-form albedos, sampling
// densities against Pdf() and against deterministic quadrature, conductor Fresnel.
//
// Tolerances. Deterministic quadrature over the hemisphere uses the midpoint rule on the square
// with the map's Jacobian; its error is O(h²), largest for the sharpest lobe used here (Phong
// n = 50 at normal incidence, where the lobe sits on the map's non-smooth centre), and
// kQuadratureTolerance = 5e-4 bounds it with margin at n = 1024. Monte Carlo results
// are compared within kSigmas = 6 estimated standard errors (two-sided p ≈ 2e-9 per check for a
// normal estimator), plus the quadrature tolerance where a quadrature is the reference.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "bsdf/brdf.h"
#include "bsdf/energy.h"
#include "bsdf/hemisphere_map.h"
#include "scene/material.h"
#include "test_util.h"
#include "util/error.h"
#include "util/math.h"
#include "util/rng.h"

using namespace wavelux;

namespace {

constexpr double kSigmas = 6;
constexpr int kQuadratureCells = 1024;  // per side of [−1, 1]²
constexpr double kQuadratureTolerance = 5e-4;
constexpr int kMcSamples = 200000;

Vec3 Direction(double theta_deg, double phi_deg = 0) {
    const double t = theta_deg * kPi / 180, p = phi_deg * kPi / 180;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Deterministic references for one (BRDF, wo): ∫ f cosθi dωi per channel and ∫ Pdf dωi.
struct Quadrature {
    std::array<double, 3> albedo{};
    double pdf_integral = 0;
};

Quadrature Integrate(const Brdf& b, const Vec3& wo, int n = kQuadratureCells) {
    Quadrature q;
    test::ForEachQuadraturePoint(n, [&](const Vec3& wi, double dw) {
        const Rgb f = b.Evaluate(wi, wo);
        for (int c = 0; c < 3; ++c) q.albedo[std::size_t(c)] += f[c] * wi.z * dw;
        q.pdf_integral += b.Pdf(wo, wi) * dw;
    });
    return q;
}

// The estimator f cosθi / pdf over Sample(), computed here (not by the library), with its
// standard error, and the fraction of rejected proposals with its binomial standard error.
struct McEstimate {
    std::array<double, 3> mean{}, se{};
    double rejected = 0, rejected_se = 0;
};

McEstimate EstimateWithSamples(const Brdf& b, const Vec3& wo, int n, std::uint64_t seed) {
    Rng rng(seed);
    std::array<double, 3> sum{}, sum2{};
    int rejected = 0;
    for (int i = 0; i < n; ++i) {
        const double u1 = rng.Uniform(), u2 = rng.Uniform(), ul = rng.Uniform();
        const BrdfSample s = b.Sample(wo, u1, u2, ul);
        if (!s.Valid()) {
            ++rejected;
            continue;
        }
        for (int c = 0; c < 3; ++c) {
            const double v = s.f[c] * s.wi.z / s.pdf;
            sum[std::size_t(c)] += v;
            sum2[std::size_t(c)] += v * v;
        }
    }
    McEstimate e;
    for (std::size_t c = 0; c < 3; ++c) {
        e.mean[c] = sum[c] / n;
        const double var = std::max(0.0, sum2[c] / n - e.mean[c] * e.mean[c]) * n / (n - 1.0);
        e.se[c] = std::sqrt(var / n);
    }
    e.rejected = double(rejected) / n;
    e.rejected_se = std::sqrt(std::max(e.rejected * (1 - e.rejected), 1.0 / n) / n);
    return e;
}

struct Case {
    std::string name;
    Brdf brdf;
};

// Every kind, with parameters from diffuse-dominated to sharp; all satisfy the energy
// conditions stated in brdf.h (Kd + Ks ≤ 1, ρd + ρs ≤ 1, R < 1).
std::vector<Case> AllCases() {
    return {
        {"lambert", Brdf::Lambert(Rgb(0.2f, 0.5f, 0.8f))},
        {"phong n=1", Brdf::Phong(Rgb(0.3f), Rgb(0.6f, 0.5f, 0.4f), 1)},
        {"phong n=50 Kd=0", Brdf::Phong(Rgb(0), Rgb(0.9f), 50)},
        {"phong n=0 Kd=0", Brdf::Phong(Rgb(0), Rgb(0.9f), 0)},
        {"ward Christensen (0.5, 0.5, 0.2)", Brdf::Ward(Rgb(0.5f), Rgb(0.5f), 0.2, 0.2)},
        {"ward ρd=0 α=0.1", Brdf::Ward(Rgb(0), Rgb(0.9f, 0.7f, 0.5f), 0.1, 0.1)},
        {"ward anisotropic", Brdf::Ward(Rgb(0.2f), Rgb(0.7f), 0.1, 0.3)},
        {"ggx α=0.1", Brdf::Ggx(Rgb(0), Rgb(0.9f, 0.6f, 0.3f), 0.1)},
        {"ggx α=0.3 + diffuse", Brdf::Ggx(Rgb(0.2f), Rgb(0.5f), 0.3)},
        {"ggx α=1", Brdf::Ggx(Rgb(0), Rgb(0.99f, 0.5f, 0.04f), 1.0)},
        {"constant albedo", Brdf::ConstantAlbedo(Rgb(0.2f), Rgb(0.7f, 0.5f, 0.3f))},
    };
}

// Outgoing directions from normal to near-grazing, at azimuths off the axes (the anisotropic
// Ward lobe is not symmetric under rotation).
std::vector<Vec3> OutgoingDirections() {
    return {Direction(0), Direction(30, 20), Direction(60, 135), Direction(80, 250)};
}

}  // namespace

// ---- BRDFs ---------------------------------------------------------------------------------

TEST_CASE("every BRDF is reciprocal: f(wi, wo) = f(wo, wi)", "[bsdf]") {
    // Helmholtz reciprocity; the values are float, so 1e-6 relative is ~8 ulp.
    for (const Case& c : AllCases()) {
        Rng rng(HashSeed(17, std::hash<std::string>{}(c.name)));
        for (int i = 0; i < 2000; ++i) {
            const Vec3 wi = test::RandomUpper(rng), wo = test::RandomUpper(rng);
            const Rgb a = c.brdf.Evaluate(wi, wo), b = c.brdf.Evaluate(wo, wi);
            INFO(c.brdf.ToString() << "  wi = " << wi << "  wo = " << wo);
            for (int k = 0; k < 3; ++k) {
                CHECK(std::isfinite(a[k]));
                CHECK(a[k] >= 0);
                CHECK(std::abs(a[k] - b[k]) <= 1e-6 * std::max(a[k], b[k]) + 1e-30);
            }
        }
    }
}

TEST_CASE("BRDFs vanish below the horizon", "[bsdf]") {
    const Vec3 up = Direction(20, 30), down{0.3, 0.1, -0.9}, horizon{1, 0, 0};
    for (const Case& c : AllCases()) {
        INFO(c.brdf.ToString());
        CHECK(c.brdf.Evaluate(down, up).IsBlack());
        CHECK(c.brdf.Evaluate(up, down).IsBlack());
        CHECK(c.brdf.Evaluate(horizon, up).IsBlack());
        CHECK(c.brdf.Pdf(up, down) == 0);
        CHECK(c.brdf.Pdf(down, up) == 0);
        CHECK_FALSE(c.brdf.Sample(down, 0.3, 0.6, 0.5).Valid());
    }
}

TEST_CASE("a sample's pdf and value are Pdf() and Evaluate() at its direction", "[bsdf]") {
    for (const Case& c : AllCases()) {
        Rng rng(23);
        for (const Vec3& wo : OutgoingDirections()) {
            for (int i = 0; i < 2000; ++i) {
                const double u1 = rng.Uniform(), u2 = rng.Uniform(), ul = rng.Uniform();
                const BrdfSample s = c.brdf.Sample(wo, u1, u2, ul);
                if (!s.Valid()) continue;
                INFO(c.brdf.ToString() << "  wo = " << wo << "  wi = " << s.wi);
                CHECK(s.wi.z > 0);
                CHECK(Length(s.wi) == Approx(1).epsilon(1e-12));
                CHECK(s.pdf == Approx(c.brdf.Pdf(wo, s.wi)).epsilon(1e-12));
                const Rgb f = c.brdf.Evaluate(s.wi, wo);
                for (int k = 0; k < 3; ++k) CHECK(s.f[k] == f[k]);
            }
        }
    }
}

// ---- BRDFs: albedo --------------------------------------------------------------------------

TEST_CASE("Lambert's directional albedo is ρ", "[bsdf]") {
    // f = ρ/π sampled ∝ cosθ/π: every sample weighs exactly ρ (zero-variance estimator).
    const Rgb rho(0.2f, 0.5f, 0.8f);
    const Brdf b = Brdf::Lambert(rho);
    CHECK(b.IsDiffuse());
    for (const Vec3& wo : OutgoingDirections()) {
        const AlbedoEstimate e = b.EstimateDirectionalAlbedo(wo, 10000, 1);
        const Quadrature q = Integrate(b, wo, 512);
        for (int k = 0; k < 3; ++k) {
            CHECK(e.mean[k] == Approx(rho[k]).epsilon(1e-6));
            CHECK(e.standard_error[k] <= 1e-6);
            CHECK(q.albedo[std::size_t(k)] == Approx(rho[k]).epsilon(1e-4));
        }
        CHECK(e.rejected == 0);
    }
}

TEST_CASE("the constant-albedo lobe reflects Kd + ρg toward every direction", "[bsdf]") {
    // ∫ (1 − wi_t·wo_t) cosθi dωi / π = 1 − wo_t · ∫ wi_t cosθi dωi / π = 1 (the tangential
    // part integrates to zero by symmetry), so the albedo is Kd + ρg exactly, at grazing too,
    // while the lobe itself varies between 0 and twice its mean: it is not Lambert.
    const Rgb kd(0.2f), rho(0.7f, 0.5f, 0.3f);
    const Brdf b = Brdf::ConstantAlbedo(kd, rho);
    CHECK_FALSE(b.IsDiffuse());
    Material m;
    m.diffuse = kd;
    m.constant_albedo = ConstantAlbedoLobe{rho};
    CHECK(Brdf::FromMaterial(m).kind() == Brdf::Kind::ConstantAlbedo);
    std::vector<Vec3> directions = OutgoingDirections();
    directions.push_back(Direction(89, 10));
    for (const Vec3& wo : directions) {
        const Quadrature q = Integrate(b, wo, 512);
        for (int k = 0; k < 3; ++k)
            CHECK(q.albedo[std::size_t(k)] == Approx(kd[k] + rho[k]).epsilon(1e-4));
        // Cosine sampling: f cos/pdf = Kd + ρg (1 − wi_t·wo_t), unbiased for the same value.
        const AlbedoEstimate e = b.EstimateDirectionalAlbedo(wo, 200000, 9);
        for (int k = 0; k < 3; ++k)
            CHECK(std::abs(e.mean[k] - (kd[k] + rho[k])) < 4 * e.standard_error[k] + 1e-6);
    }
    const Vec3 wo = Direction(80, 0), mirror{-wo.x, -wo.y, wo.z}, retro = wo;
    CHECK(b.EvaluateGlossy(mirror, wo)[0] > 1.9f * rho[0] / kPi);
    CHECK(b.EvaluateGlossy(retro, wo)[0] < 0.1f * rho[0] / kPi);
}

TEST_CASE("Phong's albedo at normal incidence is Ks, by 1D quadrature, MC and 2D quadrature",
          "[bsdf]") {
    // At wo = n the mirror direction is n, so α = θi and
    //   a = Ks (n+2)/(2π) ∫ cosⁿθ cosθ dω = Ks (n+2) ∫₀^{π/2} cosⁿ⁺¹θ sinθ dθ = Ks.
    // The 1D integral is done here by composite Simpson (20000 intervals) without the closed
    // form, then the BRDF's own estimators are compared with it.
    const double ks = 0.8;
    for (double n : {0.0, 1.0, 10.0, 50.0}) {
        const int m = 20000;
        const double h = (kPi / 2) / m;
        double sum = 0;
        for (int i = 0; i <= m; ++i) {
            const double t = i * h;
            const double g = ks * (n + 2) / (2 * kPi) * std::pow(std::cos(t), n) * std::cos(t) * 2 *
                             kPi * std::sin(t);
            sum += g * (i == 0 || i == m ? 1 : (i % 2 ? 4 : 2));
        }
        const double simpson = sum * h / 3;
        INFO("n = " << n << "  Simpson = " << simpson);
        CHECK(simpson == Approx(ks).epsilon(1e-9));

        const Brdf b = Brdf::Phong(Rgb(0), Rgb(float(ks)), n);
        const AlbedoEstimate e = b.EstimateDirectionalAlbedo({0, 0, 1}, kMcSamples, 2);
        INFO("MC = " << e.mean[0] << " ± " << e.standard_error[0]);
        CHECK(std::abs(e.mean[0] - simpson) <= kSigmas * e.standard_error[0]);
        CHECK(e.rejected == 0);  // the lobe around n lies entirely above the horizon
        const Quadrature q = Integrate(b, {0, 0, 1});
        CHECK(q.albedo[0] == Approx(simpson).epsilon(kQuadratureTolerance));
    }
}

TEST_CASE("GGX albedo at normal incidence matches a 1D integral, single scattering loses energy",
          "[bsdf]") {
    // At wo = n: G1(wo) = 1, wi is the mirror of n about h (θi = 2θh), and visible-normal
    // sampling is D(h) cosθh, so
    //   a = 2π ∫₀^{π/4} D(θh) G2(θi = 2θh) F(cosθh) cosθh sinθh dθh,
    // written here from ALGORITHMS §5 (D, Λ) independently of the library's code paths. For
    // α = 1, D = 1/π and F ≡ 1 this is 1 − ln 2: 69% of the energy is lost by ignoring
    // inter-reflections between microfacets.
    const auto integral = [](double alpha, double k, bool fresnel) {
        const auto lambda = [alpha](double theta) {
            const double t = std::tan(theta);
            return (-1 + std::sqrt(1 + alpha * alpha * t * t)) / 2;
        };
        const int m = 40000;
        const double h = (kPi / 4) / m;
        double sum = 0;
        for (int i = 0; i <= m; ++i) {
            const double t = i * h, c = std::cos(t);
            const double tan2 = std::tan(t) * std::tan(t);
            const double d =
                alpha * alpha / (kPi * std::pow(c, 4) * std::pow(alpha * alpha + tan2, 2));
            const double g2 = i == m ? 0 : 1 / (1 + lambda(2 * t));  // θi = π/2 at the end
            const double f = fresnel ? ConductorFresnel(c, k) : 1;
            const double g = 2 * kPi * d * g2 * f * c * std::sin(t);
            sum += g * (i == 0 || i == m ? 1 : (i % 2 ? 4 : 2));
        }
        return sum * h / 3;
    };
    CHECK(integral(1.0, 0, false) == Approx(1 - std::log(2.0)).epsilon(1e-7));

    for (double alpha : {0.1, 0.3, 1.0}) {
        const Rgb r(0.99f, 0.5f, 0.04f);
        const Brdf b = Brdf::Ggx(Rgb(0), r, alpha);
        const AlbedoEstimate e = b.EstimateDirectionalAlbedo({0, 0, 1}, kMcSamples, 4);
        for (int k = 0; k < 3; ++k) {
            const double ref = integral(alpha, ConductorKFromReflectance(r[k]), true);
            INFO("α = " << alpha << " R = " << r[k] << "  1D = " << ref << "  MC = " << e.mean[k]
                        << " ± " << e.standard_error[k]);
            CHECK(std::abs(e.mean[k] - ref) <= kSigmas * e.standard_error[k]);
        }
    }
    // The energy loss of single scattering (brdf.h), with R = 0.99: ≈ 0.30 at α = 1 (≤ 1 − ln 2),
    // ≈ 0.98 at α = 0.1.
    const double a_rough =
        Brdf::Ggx(Rgb(0), Rgb(0.99f), 1.0).DirectionalAlbedo({0, 0, 1}, kMcSamples, 5)[0];
    const double a_smooth =
        Brdf::Ggx(Rgb(0), Rgb(0.99f), 0.1).DirectionalAlbedo({0, 0, 1}, kMcSamples, 5)[0];
    CHECK(a_rough < 1 - std::log(2.0));
    CHECK(a_rough > 0.28);
    CHECK(a_smooth > 0.97);
}

TEST_CASE("directional albedo stays ≤ 1 (within statistical margin) for conserving parameters",
          "[bsdf]") {
    struct Bounded {
        Brdf brdf;
        double bound;  // the model's stated bound on the albedo for these parameters
    };
    std::vector<Bounded> cases = {
        {Brdf::Phong(Rgb(0.5f), Rgb(0.5f), 1), 1.0},
        {Brdf::Phong(Rgb(0.1f), Rgb(0.9f), 20), 1.0},
        {Brdf::Phong(Rgb(0), Rgb(0.99f), 200), 0.99},  // Kd + Ks
        {Brdf::Ward(Rgb(0.5f), Rgb(0.5f), 0.2, 0.2), 1.0},
        {Brdf::Ward(Rgb(0), Rgb(0.99f), 0.1, 0.1), 0.99},
        {Brdf::Ward(Rgb(0.1f), Rgb(0.89f), 0.05, 0.2), 1.0},
        {Brdf::Ggx(Rgb(0), Rgb(0.99f), 0.05), 1.0},
        {Brdf::Ggx(Rgb(0), Rgb(0.99f), 0.3), 1.0},
        {Brdf::Ggx(Rgb(0), Rgb(0.99f), 1.0), 1.0},
        {Brdf::ConstantAlbedo(Rgb(0.3f), Rgb(0.69f)), 0.99},
    };
    // Ward: up to 85° only (its albedo diverges at grazing, see the next test).
    for (const Bounded& c : cases) {
        for (double theta : {0.0, 30.0, 60.0, 75.0, 85.0}) {
            for (double phi : {0.0, 40.0, 90.0}) {
                const Vec3 wo = Direction(theta, phi);
                const AlbedoEstimate e = c.brdf.EstimateDirectionalAlbedo(wo, 50000, 6);
                INFO(c.brdf.ToString() << "  θo = " << theta << "  φo = " << phi << "  albedo "
                                       << e.mean << " ± " << e.standard_error);
                for (int k = 0; k < 3; ++k)
                    CHECK(e.mean[k] <= c.bound + kSigmas * e.standard_error[k]);
            }
        }
    }
    // GGX conductor: per channel the albedo is ordered like R (F grows with k at every angle;
    // the channels share their sampled directions, so this holds sample by sample).
    const Brdf metal = Brdf::Ggx(Rgb(0), Rgb(0.9f, 0.6f, 0.3f), 0.4);
    for (double theta : {0.0, 45.0, 80.0}) {
        const Rgb a = metal.DirectionalAlbedo(Direction(theta), 20000, 8);
        CHECK(a.r >= a.g);
        CHECK(a.g >= a.b);
        CHECK(a.r <= 1);
    }
}

TEST_CASE("Ward's albedo diverges like 1/√cosθo at grazing (a known limitation)", "[bsdf]") {
    // f ∝ 1/√(cosθi cosθo): as θo → 90° the albedo scales like 1/√cosθo and passes 1, for
    // ρs = 0.99, α = 0.2 between 89.9° and 89.99°. Ten times smaller cosθo gives √10 ≈ 3.16
    // times the albedo.
    const Brdf b = Brdf::Ward(Rgb(0), Rgb(0.99f), 0.2, 0.2);
    const AlbedoEstimate a = b.EstimateDirectionalAlbedo(Direction(89.99), kMcSamples, 9);
    const AlbedoEstimate a10 = b.EstimateDirectionalAlbedo(Direction(89.999), kMcSamples, 9);
    INFO("89.99°: " << a.mean[0] << " ± " << a.standard_error[0] << "   89.999°: " << a10.mean[0]
                    << " ± " << a10.standard_error[0]);
    CHECK(a.mean[0] - kSigmas * a.standard_error[0] > 1);
    const double ratio = a10.mean[0] / a.mean[0];
    const double ratio_se =
        ratio * std::hypot(a.standard_error[0] / a.mean[0], a10.standard_error[0] / a10.mean[0]);
    // cosθo is 10.0 times smaller to 1e-6, and the h-dependent factor changes by < 1e-3.
    CHECK(std::abs(ratio - std::sqrt(10.0)) <= kSigmas * ratio_se + 5e-3);
}

// ---- BRDFs: sampling against quadrature -----------------------------------------------------

TEST_CASE("sampling: ∫ Pdf dω = 1 − P(rejection) and E[f cos/pdf] = ∫ f cos dω", "[bsdf][slow]") {
    // Pdf() is the density of accepted directions; proposals reflected below the horizon are
    // rejected, so its integral over the hemisphere is 1 minus the rejection probability, which
    // is estimated from the same samples (binomial standard error). Lambert never rejects, and
    // neither does Phong at normal incidence (its lobe around n is entirely above the horizon):
    // those integrate to 1 exactly. The MC estimator of the albedo (computed here from Sample())
    // must match the deterministic quadrature of Evaluate().
    for (const Case& c : AllCases()) {
        for (const Vec3& wo : OutgoingDirections()) {
            const Quadrature q = Integrate(c.brdf, wo);
            const McEstimate e = EstimateWithSamples(c.brdf, wo, kMcSamples, 31);
            INFO(c.brdf.ToString() << "  wo = " << wo << "\n  ∫pdf = " << q.pdf_integral
                                   << "  rejected = " << e.rejected << " ± " << e.rejected_se);
            CHECK(std::abs(q.pdf_integral - (1 - e.rejected)) <=
                  kSigmas * e.rejected_se + kQuadratureTolerance);
            const bool no_loss = c.brdf.kind() == Brdf::Kind::Lambert ||
                                 c.brdf.kind() == Brdf::Kind::ConstantAlbedo ||
                                 (c.brdf.kind() == Brdf::Kind::Phong && wo.z == 1);
            if (no_loss) {
                CHECK(e.rejected == 0);
                CHECK(q.pdf_integral == Approx(1).epsilon(kQuadratureTolerance));
            }
            for (std::size_t k = 0; k < 3; ++k) {
                INFO("channel " << k << ": quadrature " << q.albedo[k] << "  MC " << e.mean[k]
                                << " ± " << e.se[k]);
                CHECK(std::abs(e.mean[k] - q.albedo[k]) <=
                      kSigmas * e.se[k] + kQuadratureTolerance * q.albedo[k]);
            }
        }
    }
}

TEST_CASE("sampling: sampled directions are distributed as Pdf (χ² test)", "[bsdf]") {
    // Histogram of HemisphereToUnitSquare(wi) over the accepted samples on 16 × 16 cells,
    // against expected counts N_accepted ∫_cell Pdf dω / ∫ Pdf dω (32 × 32 midpoint points per
    // cell). Conditioning on acceptance keeps the quadrature's small global bias (mostly at the
    // map's centre, largest for Phong n = 50 at normal incidence) out of the statistic; the
    // rejection rate itself is checked by the previous test. Cells expected below 5 are pooled.
    // The statistic is mapped to a normal deviate by the Wilson–Hilferty cube-root transform
    // and must stay below 5 (one-sided p ≈ 3e-7 per case).
    const int cells = 16, sub = 32, n = 200000;
    for (const Case& c : AllCases()) {
        for (const Vec3& wo : {Direction(0), Direction(60, 135)}) {
            std::vector<double> expected(std::size_t(cells * cells), 0.0);
            const int fine = cells * sub;
            const double h = 1.0 / fine;
            double total = 0;
            for (int i = 0; i < fine; ++i) {
                for (int j = 0; j < fine; ++j) {
                    const Vec2 uv{(i + 0.5) * h, (j + 0.5) * h};
                    const double p = c.brdf.Pdf(wo, UnitSquareToHemisphere(uv)) *
                                     UnitSquareToHemisphereJacobian(uv) * h * h;
                    expected[std::size_t((i / sub) * cells + j / sub)] += n * p;
                    total += p;
                }
            }
            std::vector<double> observed(expected.size(), 0.0);
            double rejected = 0;
            Rng rng(HashSeed(41, std::hash<std::string>{}(c.name), std::uint64_t(wo.z * 1e6)));
            for (int s = 0; s < n; ++s) {
                const double u1 = rng.Uniform(), u2 = rng.Uniform(), ul = rng.Uniform();
                const BrdfSample bs = c.brdf.Sample(wo, u1, u2, ul);
                if (!bs.Valid()) {
                    ++rejected;
                    continue;
                }
                const Vec2 uv = HemisphereToUnitSquare(bs.wi);
                const int i = std::min(cells - 1, int(uv.x * cells));
                const int j = std::min(cells - 1, int(uv.y * cells));
                observed[std::size_t(i * cells + j)] += 1;
            }
            for (double& e : expected) e *= (n - rejected) / (n * total);

            double chi2 = 0, pooled_e = 0, pooled_o = 0;
            int bins = 0;
            for (std::size_t b = 0; b < expected.size(); ++b) {
                if (expected[b] < 5) {
                    pooled_e += expected[b];
                    pooled_o += observed[b];
                    continue;
                }
                const double d = observed[b] - expected[b];
                chi2 += d * d / expected[b];
                ++bins;
            }
            if (pooled_e >= 5) {
                chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
                ++bins;
            } else {
                // Too little expected mass for a χ² bin: the pooled count is then (close to)
                // Poisson with mean < 5, and P(count > 25) < 1e-10.
                CHECK(pooled_o <= 25);
            }
            const double dof = bins - 1;
            const double z =
                (std::cbrt(chi2 / dof) - (1 - 2 / (9 * dof))) / std::sqrt(2 / (9 * dof));
            INFO(c.brdf.ToString()
                 << "  wo = " << wo << "  χ² = " << chi2 << " on " << dof << " dof, z = " << z);
            CHECK(z < 5);
        }
    }
}

// ---- Fresnel and materials ------------------------------------------------------------------

TEST_CASE("GGX conductor Fresnel: F(0°) = R per channel, F(90°) = 1, within [0, 1]", "[bsdf]") {
    // With η = 1 and k = 2√R/√(1 − R), F(0°) = k²/(4 + k²) = R.
    const Rgb r(0.95f, 0.64f, 0.04f);
    const Brdf b = Brdf::Ggx(Rgb(0), r, 0.3);
    const Rgb f0 = b.Fresnel(1.0), f90 = b.Fresnel(0.0);
    for (int k = 0; k < 3; ++k) {
        CHECK(std::abs(f0[k] - r[k]) <= 1e-6);
        CHECK(f90[k] == Approx(1).epsilon(1e-6));
    }
    for (double R : {0.0, 1e-4, 0.04, 0.5, 0.9, 0.999}) {
        const double k = ConductorKFromReflectance(R);
        CHECK(std::abs(ConductorFresnel(1.0, k) - R) <= 1e-12);
        for (int i = 0; i <= 200; ++i) {
            const double c = i / 200.0;
            const double f = ConductorFresnel(c, k);
            INFO("R = " << R << "  cosθ = " << c << "  F = " << f);
            CHECK(f >= 0);
            CHECK(f <= 1 + 1e-12);
            // Monotone in R at every angle (used by the albedo ordering check above).
            CHECK(ConductorFresnel(c, ConductorKFromReflectance(std::min(R + 0.01, 0.9999))) >=
                  f - 1e-12);
        }
    }
    CHECK(ConductorFresnel(0.3, 0.0) == 0);  // R = 0: index-matched, no reflection at all

    // Against the Fresnel amplitudes with complex η = 1 + ik (cosθt by the principal root):
    //   r∥ = (η cosθ − cosθt)/(η cosθ + cosθt),  r⊥ = (cosθ − η cosθt)/(cosθ + η cosθt).
    for (double R : {1e-4, 0.04, 0.5, 0.9, 0.999}) {
        const double k = ConductorKFromReflectance(R);
        const std::complex<double> eta(1.0, k);
        for (int i = 0; i <= 100; ++i) {
            const double c = i / 100.0;
            const std::complex<double> cos_t = std::sqrt(1.0 - (1 - c * c) / (eta * eta));
            const double r_par = std::norm((eta * c - cos_t) / (eta * c + cos_t));
            const double r_perp = std::norm((c - eta * cos_t) / (c + eta * cos_t));
            INFO("R = " << R << "  cosθ = " << c);
            CHECK(ConductorFresnel(c, k) == Approx(0.5 * (r_par + r_perp)).epsilon(1e-12));
        }
    }
    CHECK(Brdf::Lambert(Rgb(0.5f)).Fresnel(1.0).IsBlack());
}

TEST_CASE("BRDFs are built from materials, the Ward tangent enters via the shading frame",
          "[bsdf]") {
    Material m;
    m.name = "test";
    m.diffuse = Rgb(0.4f);
    CHECK(Brdf::FromMaterial(m).kind() == Brdf::Kind::Lambert);
    CHECK(Brdf::FromMaterial(m).IsDiffuse());

    m.phong = PhongLobe{Rgb(0.3f), 12};
    Brdf b = Brdf::FromMaterial(m);
    CHECK(b.kind() == Brdf::Kind::Phong);
    CHECK_FALSE(b.IsDiffuse());
    CHECK(b.glossy() == Rgb(0.3f));
    CHECK(b.glossy_probability() == Approx(0.3 / 0.7));
    CHECK(b.ToString().find("n=12") != std::string::npos);
    m.phong->specular = Rgb(0);
    CHECK(Brdf::FromMaterial(m).IsDiffuse());  // a black lobe is no lobe
    m.phong.reset();

    m.ggx = GgxLobe{Rgb(0.9f, 0.5f, 0.2f), 0.25f};
    b = Brdf::FromMaterial(m);
    CHECK(b.kind() == Brdf::Kind::Ggx);
    CHECK(b.Fresnel(1)[1] == Approx(0.5).epsilon(1e-6));
    CHECK(b.ToString().find("alpha=0.25") != std::string::npos);
    m.ggx.reset();

    // Anisotropic Ward, narrow (α = 0.05) along the tangent and wide (0.4) across it. With the
    // tangent along world y, tilting wi by 0.3 rad away from the mirror direction along world y
    // gives a half-vector slope ≈ 0.15: exp(−(0.15/0.05)²) ≈ 2e-4 against exp(−(0.15/0.4)²) ≈ 0.87
    // along world x.
    m.ward = WardLobe{Rgb(0.5f), 0.05f, 0.4f, Vec3{0, 1, 0}};
    b = Brdf::FromMaterial(m);
    CHECK(b.kind() == Brdf::Kind::Ward);
    const Vec3 normal{0, 0, 1};
    const Frame frame = ShadingFrame(normal, m);
    CHECK(Length(frame.s - Vec3{0, 1, 0}) <= 1e-12);
    const Vec3 wo = frame.ToLocal(normal);
    const Vec3 tilt_y = frame.ToLocal(Normalize(Vec3{0, 0.3, 1}));
    const Vec3 tilt_x = frame.ToLocal(Normalize(Vec3{0.3, 0, 1}));
    const double along_tangent = b.Evaluate(tilt_y, wo)[0];
    const double across = b.Evaluate(tilt_x, wo)[0];
    INFO("along tangent " << along_tangent << "  across " << across);
    CHECK(along_tangent < 0.1 * across);
    // A material without a Ward lobe gets an arbitrary (but valid) frame.
    m.ward.reset();
    CHECK(Length(Cross(ShadingFrame(normal, m).s, ShadingFrame(normal, m).t) - normal) <= 1e-12);
}

TEST_CASE("energy: a material reflecting more than it receives is refused where it is defined",
          "[bsdf]") {
    // ρ_d + a_g(ω) < 1 from every direction: a diffuse base of 0.5 under a GGX conductor of
    // reflectance 0.7 reflects about 1.2 at normal incidence and is refused; the shipped
    // lobes (Phong K_d 0.25 + K_s 0.65, Ward ρ_d 0.35 + ρ_s 0.45, the constant-albedo 0.3 +
    // 0.5, a rough silver GGX) conserve energy and pass.
    Material bad;
    bad.name = "hot";
    bad.diffuse = Rgb(0.5f);
    bad.ggx = GgxLobe{Rgb(0.7f), 0.3f};
    bad.origin = {"scene.json", 0, "/materials/hot"};
    CHECK_THROWS_WITH(CheckEnergyConservation(bad),
                      Catch::Contains("scene.json: /materials/hot") &&
                          Catch::Contains("material 'hot' reflects more light than it receives"));
    Material phong;
    phong.diffuse = Rgb(0.25f);
    phong.phong = PhongLobe{Rgb(0.65f), 80.0f};
    CHECK_NOTHROW(CheckEnergyConservation(phong));
    Material ward;
    ward.diffuse = Rgb(0.35f);
    ward.ward = WardLobe{Rgb(0.45f), 0.1f, 0.1f, {1, 0, 0}};
    CHECK_NOTHROW(CheckEnergyConservation(ward));
    Material furnace;
    furnace.diffuse = Rgb(0.3f);
    furnace.constant_albedo = ConstantAlbedoLobe{Rgb(0.5f)};
    CHECK_NOTHROW(CheckEnergyConservation(furnace));
    Material silver;
    silver.ggx = GgxLobe{Rgb(0.92f), 0.15f};
    CHECK_NOTHROW(CheckEnergyConservation(silver));
    // Over the constant-albedo lobe's exact total the check must see 1.1 ≥ 1.
    Material over = furnace;
    over.diffuse = Rgb(0.6f);
    CHECK_THROWS_AS(CheckEnergyConservation(over), SceneError);
}
