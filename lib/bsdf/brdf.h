#pragma once
// Reflectance models for glossy radiance (ALGORITHMS §5): a Lambertian term plus at most one
// glossy lobe, evaluated and importance-sampled in the local shading frame. docs/glossy.md
// derives the models' energy bounds and sampling densities.
//
// Conventions. Every direction is a unit vector in the local frame (z = surface normal, x = the
// material's tangent, see ShadingFrame) pointing *away* from the surface: wi towards the light,
// wo towards the viewer. Values are zero when either direction is at or below the horizon
// (z ≤ 0); a two-sided material is handled by the caller flipping the frame. f has units 1/sr.
//
//   Lambert  f = Kd / π.
//   Phong    f = Kd/π + Ks (n+2)/(2π) cosⁿα, α the angle between wo and the mirror image of wi
//            (cosα = wo · (−wi.x, −wi.y, wi.z)); zero where cosα ≤ 0.
//   Ward     f = Kd/π + ρs exp(−[(h·x/αx)² + (h·y/αy)²]/(h·n)²) / (4π αx αy √(cosθi cosθo)),
//            h = wi + wo (any length); isotropic when αx = αy.
//   GGX      f = Kd/π + D(h) G2(wi, wo) F(wo·h) / (4 cosθi cosθo), Trowbridge–Reitz D with
//            roughness α, height-correlated Smith G2 = 1/(1 + Λ(wi) + Λ(wo)), conductor Fresnel
//            with η = 1, k = 2√R/√(1 − R) per channel (F(0°) = R); the diffuse term is added.
//   Constant albedo  f = Kd/π + ρg (1 − wi_t·wo_t)/π, wi_t, wo_t the tangential parts.
//
// Energy, a(wo) = ∫ f cosθi dωi: Lambert a = Kd and constant albedo a = Kd + ρg for every wo;
// Phong a ≤ Kd + Ks; Ward a < ρd + ρs for α ≤ 0.2 and θo ≤ 85°, but diverging like 1/√cosθo as
// θo → 90° (clamp grazing directions if that matters); GGX single scattering, a ≤ 1 but not
// bounded by R (F → 1 at grazing), far below 1 when rough (≤ 1 − ln 2 at α = 1, θo = 0).
// Sampling: the lobes are mixed with probabilities proportional to their reflectances; a
// direction below the horizon is rejected (pdf = 0 in BrdfSample), and Pdf() is the density of
// the accepted directions, which integrates over the hemisphere to 1 − P(rejection).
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
    // Draws wi given wo from the glossy lobe alone: pdf is the lobe's own density and f is
    // EvaluateGlossy(wi, wo) (invalid for a diffuse BRDF). The lobes are reciprocal, so the
    // same call draws an outgoing direction for a given incoming one.
    BrdfSample SampleGlossyLobe(const Vec3& wo, double u1, double u2) const;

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
