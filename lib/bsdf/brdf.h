#pragma once
// Reflectance models for glossy radiance (ALGORITHMS §5): a Lambertian term plus at most one
// glossy lobe, evaluated and importance-sampled in the local shading frame.
//
// Conventions. Every direction is a unit vector in the local frame (z = surface normal, x = the
// material's tangent, see ShadingFrame) pointing *away* from the surface: wi towards the light,
// wo towards the viewer. Values are zero when either direction is at or below the horizon
// (z ≤ 0); a two-sided material is handled by the caller flipping the frame. f has units 1/sr.
//
//   Lambert  f = Kd / π.
//   Phong    f = Kd/π + Ks (n+2)/(2π) cosⁿα, α the angle between wo and the mirror image of wi
//            (cosα = wo · (−wi.x, −wi.y, wi.z), symmetric in wi and wo). The lobe is taken to be
//            zero where cosα ≤ 0 (only matters for n = 0, where it keeps the lobe's support equal
//            to the half-space its sampler covers).
//   Ward     f = Kd/π + ρs exp(−[(h·x/αx)² + (h·y/αy)²]/(h·n)²) / (4π αx αy √(cosθi cosθo)),
//            h = wi + wo (any length); isotropic when αx = αy.
//   GGX      f = Kd/π + D(h) G2(wi, wo) F(wo·h) / (4 cosθi cosθo), Trowbridge–Reitz D with
//            roughness α, height-correlated Smith G2 = 1/(1 + Λ(wi) + Λ(wo)) and the conductor
//            Fresnel with η = 1, k = 2√R/√(1 − R) per channel, so that F(0°) = R exactly. The
//            diffuse term is simply added (not layered).
//   Constant albedo  f = Kd/π + ρg (1 − wi_t·wo_t)/π, wi_t = (wi.x, wi.y) and wo_t the
//            tangential parts: a broad lobe, twice the mean toward the grazing mirror direction
//            and zero toward grazing retro-reflection, non-negative since |wi_t·wo_t| ≤ 1.
//
// Energy conservation (directional albedo a(wo) = ∫ f cosθi dωi ≤ 1):
//   Lambert: a = Kd exactly.
//   Phong: the lobe's albedo is exactly Ks at normal incidence and smaller elsewhere (it tends
//          to Ks cosθo for large n; part of the lobe is clipped by the horizon), so the model
//          conserves energy whenever Kd + Ks ≤ 1.
//   Ward: the normalisation is exact only in the small-α limit. For α ≤ 0.2 and θo ≤ 85° the
//          albedo stays below ρd + ρs (ρs = 0.99, α = 0.2: 0.89 at 0°, 0.21 at 80°), but the
//          1/√(cosθi cosθo) factor makes it diverge like 1/√cosθo as θo → 90°, for every α
//          (same lobe: 0.66 at 89.9°, 2.1 at 89.99°). Clamp grazing directions if that matters.
//   Constant albedo: a = Kd + ρg exactly for every wo, since ∫ wi_t cosθi dωi = 0 (the
//          verification model of the glossy white furnace).
//   GGX: single scattering only. Light that would bounce between microfacets is lost, so even
//          with R → 1 the albedo falls well below 1 at high roughness: at normal incidence and
//          α = 1 it is at most 1 − ln 2 ≈ 0.31 (the F ≡ 1 value; R = 0.99 gives 0.30 at α = 1,
//          0.87 at α = 0.3, 0.98 at α = 0.1). It never exceeds 1 (F ≤ 1 and G2 ≤ G1), but it is
//          not bounded by R either: the conductor Fresnel term rises to 1 at grazing angles.
//
// Sampling. Lambert and the constant-albedo lobe: cosine-weighted. Phong: ∝ cosⁿ around the mirror
// direction of wo. Ward: the half vector from the lobe's Gaussian in slope space (pdf_h = e^{…}/(π
// αx αy cos³θh)). GGX: the distribution of normals visible from wo (Heitz 2018), pdf = G1(wo) D(h)
// / (4 cosθo). Half-vector densities become densities of wi through dωh/dωi = 1/(4 wo·h). A sampled
// direction below the horizon is rejected (pdf = 0 in BrdfSample); Pdf() is the density of the
// accepted directions, so it integrates over the hemisphere to 1 − P(rejection). The two lobes
// are mixed with constant probabilities proportional to the average diffuse and glossy
// reflectances (Kd against Ks, ρs or R); Pdf() returns the mixture density.
//
// Brdf is a small value type (under 100 bytes, no heap); every method is const and thread-safe.

#include <array>
#include <cstdint>
#include <string>

#include "bsdf/hemisphere_map.h"
#include "geometry/vec.h"
#include "scene/material.h"
#include "util/rgb.h"

namespace wavelux {

// One sampled incident direction. pdf == 0 means "no sample" (the proposal fell below the
// horizon, or wo itself is below it): the estimator's contribution is then zero.
struct BrdfSample {
    Vec3 wi;
    double pdf = 0;  // solid-angle density of wi (mixture density over both lobes)
    Rgb f;           // Evaluate(wi, wo)
    bool Valid() const { return pdf > 0; }
};

// Monte Carlo estimate of the directional albedo ∫ f(wi, wo) cosθi dωi.
struct AlbedoEstimate {
    Rgb mean;
    Rgb standard_error;  // sample standard deviation / √N, per channel
    int samples = 0;
    int rejected = 0;  // samples whose direction fell below the horizon
};

// Conductor Fresnel reflectance for η = 1 + ik at incidence cosine `cos_theta` (clamped to
// [0, 1]); equal to k²/(4 + k²) at normal incidence and 1 at grazing incidence.
double ConductorFresnel(double cos_theta, double k);
// The k that gives normal-incidence reflectance R ∈ [0, 1): k = 2√R / √(1 − R).
double ConductorKFromReflectance(double reflectance);

class Brdf {
  public:
    enum class Kind { Lambert, Phong, Ward, Ggx, ConstantAlbedo };

    // Black Lambertian.
    Brdf() = default;
    static Brdf Lambert(const Rgb& kd);
    static Brdf Phong(const Rgb& kd, const Rgb& ks, double exponent);
    static Brdf Ward(const Rgb& kd, const Rgb& rho_s, double alpha_x, double alpha_y);
    static Brdf Ggx(const Rgb& kd, const Rgb& reflectance, double alpha);
    static Brdf ConstantAlbedo(const Rgb& kd, const Rgb& rho_g);
    // The material's diffuse reflectance plus its glossy lobe, if any. The Ward tangent is not
    // stored here: it enters through the shading frame (ShadingFrame below).
    static Brdf FromMaterial(const Material& m);

    Kind kind() const { return kind_; }
    const Rgb& diffuse() const { return kd_; }
    // Ks (Phong), ρs (Ward), R (GGX) or ρg (constant albedo); black for Lambert.
    const Rgb& glossy() const { return glossy_; }
    // Probability with which Sample() draws from the glossy lobe.
    double glossy_probability() const { return glossy_probability_; }
    // True when the BRDF is constant (no glossy lobe, or a black one).
    bool IsDiffuse() const { return kind_ == Kind::Lambert || glossy_.IsBlack(); }

    // f(wi, wo), local frame, zero unless both directions are strictly above the horizon.
    Rgb Evaluate(const Vec3& wi, const Vec3& wo) const;
    // The glossy lobe alone, f − Kd/π (zero for Lambert and below the horizon).
    Rgb EvaluateGlossy(const Vec3& wi, const Vec3& wo) const;
    // Rough angular half-width of the glossy lobe in radians (how far from its peak the lobe
    // falls to about half): √(2 ln 2 / n) for Phong, 2α for Ward and GGX (the lobe of the
    // reflected direction is about twice as wide as that of the half vector); π/2 for Lambert
    // and the constant-albedo lobe.
    // Sets directional resolution and final-gather sampling density, not physics.
    double LobeWidth() const;
    // Draws wi given wo from the lobe mixture; u1, u2 ∈ [0, 1) place the direction within the
    // chosen lobe and u_lobe ∈ [0, 1) chooses the lobe.
    BrdfSample Sample(const Vec3& wo, double u1, double u2, double u_lobe) const;
    // Solid-angle density with which Sample(wo, …) returns wi (zero below the horizon).
    double Pdf(const Vec3& wo, const Vec3& wi) const;

    // Directional albedo ∫ f cosθi dωi by Monte Carlo with Sample() and an Rng(seed) stream.
    AlbedoEstimate EstimateDirectionalAlbedo(const Vec3& wo, int samples, std::uint64_t seed) const;
    Rgb DirectionalAlbedo(const Vec3& wo, int samples, std::uint64_t seed) const {
        return EstimateDirectionalAlbedo(wo, samples, seed).mean;
    }

    // GGX conductor Fresnel per channel (black for the other kinds).
    Rgb Fresnel(double cos_theta) const;

    std::string ToString() const;

  private:
    // The glossy lobe alone (no diffuse term); both directions above the horizon.
    Rgb GlossyEvaluate(const Vec3& wi, const Vec3& wo) const;
    Vec3 SampleGlossy(const Vec3& wo, double u1, double u2) const;
    double GlossyPdf(const Vec3& wo, const Vec3& wi) const;

    Kind kind_ = Kind::Lambert;
    Rgb kd_;
    Rgb glossy_;
    double exponent_ = 0;               // Phong n
    double alpha_x_ = 1, alpha_y_ = 1;  // Ward αx, αy; GGX α in both
    std::array<double, 3> k_{};         // GGX conductor k per channel
    double glossy_probability_ = 0;
};

// The local frame in which Brdf::FromMaterial(m) is to be evaluated at a point with unit
// normal `normal`: for a Ward lobe its tangent (projected into the tangent plane) is the x axis,
// otherwise any tangent.
Frame ShadingFrame(const Vec3& normal, const Material& m);

}  // namespace wavelux
