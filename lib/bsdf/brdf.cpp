#include "bsdf/brdf.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "util/check.h"
#include "util/math.h"
#include "util/rng.h"

namespace wavelux {
namespace {

bool IsReflectance(const Rgb& c) {
    for (int i = 0; i < 3; ++i)
        if (!(c[i] >= 0.0f && c[i] < 1.0f)) return false;
    return true;
}

// Mirror image about the normal: 2 (n·w) n − w with n = z.
Vec3 Mirror(const Vec3& w) {
    return {-w.x, -w.y, w.z};
}

// Reflection of wo about the unit half vector h. A half vector facing away from wo cannot be
// the half vector of (wi, wo) for any wi; the proposal is then rejected (returned below the
// horizon), which keeps the density of accepted directions equal to GlossyPdf.
Vec3 Reflect(const Vec3& wo, const Vec3& h) {
    const double c = Dot(wo, h);
    if (!(c > 0)) return {0, 0, -1};
    return h * (2 * c) - wo;
}

// Unit vector around `axis` with cosine `cos_a` to it and azimuth `phi`.
Vec3 AroundAxis(const Vec3& axis, double cos_a, double phi) {
    const double sin_a = std::sqrt(std::max(0.0, 1 - cos_a * cos_a));
    const Frame f = Frame::FromNormal(axis);
    return f.FromLocal({sin_a * std::cos(phi), sin_a * std::sin(phi), cos_a});
}

Vec3 SampleCosine(double u1, double u2) {
    const double r = std::sqrt(u1), phi = 2 * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1 - u1))};
}

// ---- Ward -----------------------------------------------------------------------------------

// exp(−[(hx/αx)² + (hy/αy)²] / hz²) for any positive multiple of the half vector.
double WardExp(const Vec3& h, double ax, double ay) {
    const double sx = h.x / (ax * h.z), sy = h.y / (ay * h.z);
    return std::exp(-(sx * sx + sy * sy));
}

// ---- GGX ------------------------------------------------------------------------------------

double GgxD(double cos_h, double alpha) {
    const double a2 = alpha * alpha;
    const double c2 = cos_h * cos_h;
    const double d = c2 * (a2 - 1) + 1;  // = cos²θh (α² + tan²θh)
    return a2 / (kPi * d * d);
}

// Smith Λ for the Trowbridge–Reitz distribution: (−1 + √(1 + α² tan²θ)) / 2.
double GgxLambda(double cos_theta, double alpha) {
    const double c2 = cos_theta * cos_theta;
    const double a2_tan2 = alpha * alpha * std::max(0.0, 1 - c2) / c2;
    // (√(1 + x) − 1)/2 = x / (2 (√(1 + x) + 1)): no cancellation for small x.
    return a2_tan2 / (2 * (std::sqrt(1 + a2_tan2) + 1));
}

// A normal drawn from the distribution of microfacet normals visible from `wo` (Heitz 2018:
// stretch to α = 1, sample the projected hemisphere as a disk warped towards the view, unstretch).
Vec3 SampleGgxVisibleNormal(const Vec3& wo, double alpha, double u1, double u2) {
    const Vec3 v = Normalize(Vec3{alpha * wo.x, alpha * wo.y, wo.z});
    const double len2 = v.x * v.x + v.y * v.y;
    const Vec3 t1 = len2 > 0 ? Vec3{-v.y, v.x, 0} / std::sqrt(len2) : Vec3{1, 0, 0};
    const Vec3 t2 = Cross(v, t1);
    const double r = std::sqrt(u1), phi = 2 * kPi * u2;
    const double p1 = r * std::cos(phi);
    const double s = 0.5 * (1 + v.z);
    const double p2 = (1 - s) * std::sqrt(std::max(0.0, 1 - p1 * p1)) + s * r * std::sin(phi);
    const Vec3 nh = t1 * p1 + t2 * p2 + v * std::sqrt(std::max(0.0, 1 - p1 * p1 - p2 * p2));
    return Normalize(Vec3{alpha * nh.x, alpha * nh.y, std::max(1e-12, nh.z)});
}

}  // namespace

double ConductorFresnel(double cos_theta, double k) {
    if (!(k > 0)) return 0;  // η = 1, k = 0: index-matched, nothing is reflected
    // The exact Fresnel equations for a complex index η + ik (here η = 1) from vacuum, in real
    // arithmetic: with a² + b² = √((η² − k² − sin²θ)² + 4η²k²) and a² = (a² + b² + η² − k² −
    // sin²θ)/2,
    //   R⊥ = (a² + b² − 2a cosθ + cos²θ) / (a² + b² + 2a cosθ + cos²θ),
    //   R∥ = R⊥ (cos²θ (a² + b²) − 2a cosθ sin²θ + sin⁴θ) / (… + 2a cosθ sin²θ + sin⁴θ),
    // F = (R⊥ + R∥)/2. The test checks it against the complex-amplitude form.
    const double c = std::clamp(cos_theta, 0.0, 1.0);
    const double c2 = c * c, s2 = 1 - c2;
    const double k2 = k * k;
    const double t0 = 1 - k2 - s2;
    const double a2b2 = std::sqrt(t0 * t0 + 4 * k2);
    const double a = std::sqrt(std::max(0.0, 0.5 * (a2b2 + t0)));
    const double t1 = a2b2 + c2, t2 = 2 * a * c;
    const double r_perpendicular = (t1 - t2) / (t1 + t2);
    const double t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
    const double r_parallel = r_perpendicular * (t3 - t4) / (t3 + t4);
    return 0.5 * (r_perpendicular + r_parallel);
}

double ConductorKFromReflectance(double reflectance) {
    WAVELUX_CHECK(reflectance >= 0 && reflectance < 1);
    return 2 * std::sqrt(reflectance) / std::sqrt(1 - reflectance);
}

// ---- construction ---------------------------------------------------------------------------

namespace {
double GlossyProbability(const Rgb& kd, const Rgb& glossy) {
    const double d = kd.Average(), s = glossy.Average();
    return d + s > 0 ? s / (d + s) : 0.0;
}
}  // namespace

Brdf Brdf::Lambert(const Rgb& kd) {
    WAVELUX_CHECK(IsReflectance(kd));
    Brdf b;
    b.kd_ = kd;
    return b;
}

Brdf Brdf::Phong(const Rgb& kd, const Rgb& ks, double exponent) {
    WAVELUX_CHECK(IsReflectance(kd) && IsReflectance(ks));
    WAVELUX_CHECK(exponent >= 0 && std::isfinite(exponent));
    Brdf b;
    b.kind_ = Kind::Phong;
    b.kd_ = kd;
    b.glossy_ = ks;
    b.exponent_ = exponent;
    b.glossy_probability_ = GlossyProbability(kd, ks);
    return b;
}

Brdf Brdf::Ward(const Rgb& kd, const Rgb& rho_s, double alpha_x, double alpha_y) {
    WAVELUX_CHECK(IsReflectance(kd) && IsReflectance(rho_s));
    WAVELUX_CHECK(alpha_x > 0 && alpha_y > 0 && std::isfinite(alpha_x) && std::isfinite(alpha_y));
    Brdf b;
    b.kind_ = Kind::Ward;
    b.kd_ = kd;
    b.glossy_ = rho_s;
    b.alpha_x_ = alpha_x;
    b.alpha_y_ = alpha_y;
    b.glossy_probability_ = GlossyProbability(kd, rho_s);
    return b;
}

Brdf Brdf::Ggx(const Rgb& kd, const Rgb& reflectance, double alpha) {
    WAVELUX_CHECK(IsReflectance(kd) && IsReflectance(reflectance));
    WAVELUX_CHECK(alpha > 0 && alpha <= 1);
    Brdf b;
    b.kind_ = Kind::Ggx;
    b.kd_ = kd;
    b.glossy_ = reflectance;
    b.alpha_x_ = b.alpha_y_ = alpha;
    for (int c = 0; c < 3; ++c) b.k_[std::size_t(c)] = ConductorKFromReflectance(reflectance[c]);
    b.glossy_probability_ = GlossyProbability(kd, reflectance);
    return b;
}

Brdf Brdf::ConstantAlbedo(const Rgb& kd, const Rgb& rho_g) {
    WAVELUX_CHECK(IsReflectance(kd) && IsReflectance(rho_g));
    Brdf b;
    b.kind_ = Kind::ConstantAlbedo;
    b.kd_ = kd;
    b.glossy_ = rho_g;
    b.glossy_probability_ = GlossyProbability(kd, rho_g);
    return b;
}

Brdf Brdf::FromMaterial(const Material& m) {
    if (m.phong) return Phong(m.diffuse, m.phong->specular, m.phong->exponent);
    if (m.ward) return Ward(m.diffuse, m.ward->specular, m.ward->alpha_x, m.ward->alpha_y);
    if (m.ggx) return Ggx(m.diffuse, m.ggx->reflectance, m.ggx->roughness);
    if (m.constant_albedo) return ConstantAlbedo(m.diffuse, m.constant_albedo->reflectance);
    return Lambert(m.diffuse);
}

Frame ShadingFrame(const Vec3& normal, const Material& m) {
    if (m.ward) return Frame::FromNormalTangent(normal, m.ward->tangent);
    return Frame::FromNormal(normal);
}

// ---- evaluation -----------------------------------------------------------------------------

Rgb Brdf::GlossyEvaluate(const Vec3& wi, const Vec3& wo) const {
    switch (kind_) {
        case Kind::Lambert:
            return {};
        case Kind::Phong: {
            // Symmetric form of wo · Mirror(wi).
            const double cos_a = wi.z * wo.z - (wi.x * wo.x + wi.y * wo.y);
            if (cos_a <= 0) return {};
            const double n = exponent_;
            return glossy_ * float((n + 2) / (2 * kPi) * std::pow(cos_a, n));
        }
        case Kind::Ward: {
            const Vec3 h = wi + wo;
            const double v = WardExp(h, alpha_x_, alpha_y_) /
                             (4 * kPi * alpha_x_ * alpha_y_ * std::sqrt(wi.z * wo.z));
            return glossy_ * float(v);
        }
        case Kind::Ggx: {
            const Vec3 h = Normalize(wi + wo);
            const double alpha = alpha_x_;
            const double g2 = 1 / (1 + (GgxLambda(wi.z, alpha) + GgxLambda(wo.z, alpha)));
            const double common = GgxD(h.z, alpha) * g2 / (4 * wi.z * wo.z);
            // wi·h = wo·h; the average keeps f(wi, wo) and f(wo, wi) bit-identical.
            const double cos_d = 0.5 * (Dot(wi, h) + Dot(wo, h));
            Rgb f;
            for (int c = 0; c < 3; ++c)
                f[c] = float(common * ConductorFresnel(cos_d, k_[std::size_t(c)]));
            return f;
        }
        case Kind::ConstantAlbedo:
            return glossy_ * float((1 - (wi.x * wo.x + wi.y * wo.y)) * kInvPi);
    }
    return {};
}

Rgb Brdf::Evaluate(const Vec3& wi, const Vec3& wo) const {
    if (!(wi.z > 0) || !(wo.z > 0)) return {};
    Rgb f = kd_ * float(kInvPi);
    if (kind_ != Kind::Lambert) f += GlossyEvaluate(wi, wo);
    return f;
}

Rgb Brdf::EvaluateGlossy(const Vec3& wi, const Vec3& wo) const {
    if (!(wi.z > 0) || !(wo.z > 0) || kind_ == Kind::Lambert) return {};
    return GlossyEvaluate(wi, wo);
}

double Brdf::LobeWidth() const {
    switch (kind_) {
        case Kind::Lambert:
        case Kind::ConstantAlbedo:
            return kPi / 2;
        case Kind::Phong:
            return std::min(kPi / 2, std::sqrt(2 * std::log(2.0) / std::max(exponent_, 1e-3)));
        case Kind::Ward:
            return std::min(kPi / 2, 2 * std::sqrt(alpha_x_ * alpha_y_));
        case Kind::Ggx:
            return std::min(kPi / 2, 2 * alpha_x_);
    }
    return kPi / 2;
}

Rgb Brdf::Fresnel(double cos_theta) const {
    if (kind_ != Kind::Ggx) return {};
    Rgb f;
    for (int c = 0; c < 3; ++c) f[c] = float(ConductorFresnel(cos_theta, k_[std::size_t(c)]));
    return f;
}

// ---- sampling -------------------------------------------------------------------------------

Vec3 Brdf::SampleGlossy(const Vec3& wo, double u1, double u2) const {
    switch (kind_) {
        case Kind::Lambert:
        case Kind::ConstantAlbedo:
            return SampleCosine(u1, u2);
        case Kind::Phong: {
            // pdf ∝ cosⁿα on the hemisphere around the mirror direction: cosα = u^{1/(n+1)}.
            const double cos_a = std::pow(1 - u1, 1 / (exponent_ + 1));
            return AroundAxis(Mirror(wo), cos_a, 2 * kPi * u2);
        }
        case Kind::Ward: {
            // Slope (hx/hz, hy/hz) from the anisotropic Gaussian exp(−sx²/αx² − sy²/αy²)/(παxαy):
            // radius² = −ln(1 − u1) is exponential, the angle uniform.
            const double r = std::sqrt(-std::log(1 - u1)), phi = 2 * kPi * u2;
            const Vec3 h =
                Normalize(Vec3{alpha_x_ * r * std::cos(phi), alpha_y_ * r * std::sin(phi), 1.0});
            return Reflect(wo, h);
        }
        case Kind::Ggx:
            return Reflect(wo, SampleGgxVisibleNormal(wo, alpha_x_, u1, u2));
    }
    return {};
}

double Brdf::GlossyPdf(const Vec3& wo, const Vec3& wi) const {
    switch (kind_) {
        case Kind::Lambert:
        case Kind::ConstantAlbedo:
            return wi.z * kInvPi;
        case Kind::Phong: {
            const double cos_a = Dot(Mirror(wo), wi);
            if (cos_a <= 0) return 0;
            return (exponent_ + 1) / (2 * kPi) * std::pow(cos_a, exponent_);
        }
        case Kind::Ward: {
            const Vec3 h = Normalize(wi + wo);
            const double cos_oh = Dot(wo, h);
            if (!(cos_oh > 0) || !(h.z > 0)) return 0;
            const double pdf_h =
                WardExp(h, alpha_x_, alpha_y_) / (kPi * alpha_x_ * alpha_y_ * h.z * h.z * h.z);
            return pdf_h / (4 * cos_oh);
        }
        case Kind::Ggx: {
            const Vec3 h = Normalize(wi + wo);
            if (!(Dot(wo, h) > 0)) return 0;
            // D_wo(h) = G1(wo) max(0, wo·h) D(h) / cosθo, times 1/(4 wo·h).
            const double alpha = alpha_x_;
            const double g1 = 1 / (1 + GgxLambda(wo.z, alpha));
            return g1 * GgxD(h.z, alpha) / (4 * wo.z);
        }
    }
    return 0;
}

double Brdf::Pdf(const Vec3& wo, const Vec3& wi) const {
    if (!(wi.z > 0) || !(wo.z > 0)) return 0;
    const double p = glossy_probability_;
    double pdf = 0;
    if (p < 1) pdf += (1 - p) * wi.z * kInvPi;
    if (p > 0) pdf += p * GlossyPdf(wo, wi);
    return pdf;
}

namespace {

// A sample at direction wi with density pdf(wi) and value f(wi), or none (pdf 0) when wi is at
// or below the horizon or has no density.
template <typename Pdf, typename F>
BrdfSample MakeSample(const Vec3& wi, Pdf&& pdf, F&& f) {
    BrdfSample s;
    s.wi = wi;
    if (!(wi.z > 0)) return s;
    const double p = pdf(wi);
    if (!(p > 0)) return s;
    s.pdf = p;
    s.f = f(wi);
    return s;
}

}  // namespace

BrdfSample Brdf::Sample(const Vec3& wo, double u1, double u2, double u_lobe) const {
    if (!(wo.z > 0)) return {};
    const Vec3 wi = u_lobe < glossy_probability_ ? SampleGlossy(wo, u1, u2) : SampleCosine(u1, u2);
    return MakeSample(
        wi, [&](const Vec3& w) { return Pdf(wo, w); },
        [&](const Vec3& w) { return Evaluate(w, wo); });
}

BrdfSample Brdf::SampleGlossyLobe(const Vec3& wo, double u1, double u2) const {
    if (!(wo.z > 0) || IsDiffuse()) return {};
    return MakeSample(
        SampleGlossy(wo, u1, u2), [&](const Vec3& w) { return GlossyPdf(wo, w); },
        [&](const Vec3& w) { return GlossyEvaluate(w, wo); });
}

AlbedoEstimate Brdf::EstimateDirectionalAlbedo(const Vec3& wo, int samples,
                                               std::uint64_t seed) const {
    WAVELUX_CHECK(samples > 1);
    Rng rng(seed);
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
    AlbedoEstimate e;
    e.samples = samples;
    for (int i = 0; i < samples; ++i) {
        const double u1 = rng.Uniform(), u2 = rng.Uniform(), ul = rng.Uniform();
        const BrdfSample s = Sample(wo, u1, u2, ul);
        if (!s.Valid()) {
            ++e.rejected;
            continue;
        }
        const double w = s.wi.z / s.pdf;
        for (int c = 0; c < 3; ++c) {
            const double v = s.f[c] * w;
            sum[c] += v;
            sum2[c] += v * v;
        }
    }
    const double n = samples;
    for (int c = 0; c < 3; ++c) {
        const double mean = sum[c] / n;
        const double var = std::max(0.0, (sum2[c] / n - mean * mean) * n / (n - 1));
        e.mean[c] = float(mean);
        e.standard_error[c] = float(std::sqrt(var / n));
    }
    return e;
}

std::string Brdf::ToString() const {
    const auto rgb = [](const Rgb& c) { return fmt::format("[{}, {}, {}]", c.r, c.g, c.b); };
    switch (kind_) {
        case Kind::Lambert:
            return fmt::format("Brdf(lambert kd={})", rgb(kd_));
        case Kind::Phong:
            return fmt::format("Brdf(phong kd={} ks={} n={} p_glossy={})", rgb(kd_), rgb(glossy_),
                               exponent_, glossy_probability_);
        case Kind::Ward:
            return fmt::format("Brdf(ward kd={} rho_s={} alpha_x={} alpha_y={} p_glossy={})",
                               rgb(kd_), rgb(glossy_), alpha_x_, alpha_y_, glossy_probability_);
        case Kind::Ggx:
            return fmt::format("Brdf(ggx kd={} R={} alpha={} p_glossy={})", rgb(kd_), rgb(glossy_),
                               alpha_x_, glossy_probability_);
        case Kind::ConstantAlbedo:
            return fmt::format("Brdf(constant-albedo kd={} rho_g={} p_glossy={})", rgb(kd_),
                               rgb(glossy_), glossy_probability_);
    }
    return "Brdf(?)";
}

}  // namespace wavelux
