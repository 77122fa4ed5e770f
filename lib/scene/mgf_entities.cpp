#include "scene/mgf_entities.h"
#include "util/math.h"

#include <algorithm>
#include <cmath>

namespace wavelux::mgf {
namespace {

constexpr double kLuminousEfficacy = 179.0;  // lm/W (Radiance's white-light efficacy)
constexpr float kMaxReflectance = 0.999f;    // the material model needs ρ < 1

Mat3 Inverse(const Mat3& m) {
    const double a = m[0][0], b = m[0][1], c = m[0][2];
    const double d = m[1][0], e = m[1][1], f = m[1][2];
    const double g = m[2][0], h = m[2][1], i = m[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    Mat3 r;
    r[0] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det};
    r[1] = {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det};
    r[2] = {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
    return r;
}

// XYZ → linear RGB for the Rec. 709 primaries with the equal-energy white point.
const Mat3& XyzToRgb() {
    static const Mat3 m = [] {
        const double xy[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
        Mat3 p;  // columns: XYZ of each primary with Y = 1
        for (int k = 0; k < 3; ++k) {
            p[0][k] = xy[k][0] / xy[k][1];
            p[1][k] = 1.0;
            p[2][k] = (1.0 - xy[k][0] - xy[k][1]) / xy[k][1];
        }
        // Scale the primaries so RGB (1, 1, 1) is the white point E, XYZ (1, 1, 1).
        const Vec3 s = Mul(Inverse(p), Vec3{1, 1, 1});
        for (int r = 0; r < 3; ++r) {
            p[r][0] *= s.x;
            p[r][1] *= s.y;
            p[r][2] *= s.z;
        }
        return Inverse(p);
    }();
    return m;
}

// Piecewise-Gaussian fit of the CIE 1931 2° colour matching functions (Wyman, Sloan and
// Shirley 2013); accurate to well under the precision of MGF spectra.
double Lobe(double l, double mu, double s1, double s2) {
    const double t = (l - mu) / (l < mu ? s1 : s2);
    return std::exp(-0.5 * t * t);
}
Vec3 Cmf(double l) {
    const double x = 1.056 * Lobe(l, 599.8, 37.9, 31.0) + 0.362 * Lobe(l, 442.0, 16.0, 26.7) -
                     0.065 * Lobe(l, 501.1, 20.4, 26.2);
    const double y = 0.821 * Lobe(l, 568.8, 46.9, 40.5) + 0.286 * Lobe(l, 530.9, 16.3, 31.1);
    const double z = 1.217 * Lobe(l, 437.0, 11.8, 36.0) + 0.681 * Lobe(l, 459.0, 26.0, 13.8);
    return {x, y, z};
}

// XYZ of a spectrum given as a function of wavelength (nm), integrated over 380–780 nm.
template <typename F>
Vec3 SpectrumXyz(F&& spectrum) {
    Vec3 xyz{};
    for (double l = 380; l <= 780; l += 1) xyz += Cmf(l) * spectrum(l);
    return xyz;
}

}  // namespace

Vec3 ChromaticityXyz(double x, double y) {
    return {x / y, 1.0, (1 - x - y) / y};
}

Vec3 SampledSpectrumXyz(double lo, double hi, const std::vector<double>& values) {
    const double step = (hi - lo) / double(values.size() - 1);
    return SpectrumXyz([&](double lambda) {
        if (lambda < lo || lambda > hi) return 0.0;
        const double f = (lambda - lo) / step;
        const std::size_t i = std::min(std::size_t(f), values.size() - 2);
        const double w = f - double(i);
        return values[i] * (1 - w) + values[i + 1] * w;
    });
}

Vec3 BlackbodyXyz(double kelvin) {
    return SpectrumXyz([&](double lambda) {
        const double lm = lambda * 1e-9;
        return 1e-30 / (std::pow(lm, 5) * std::expm1(1.4388e-2 / (lm * kelvin)));
    });
}

Rgb ToRgb(const Color& c) {
    const Vec3 v = Mul(XyzToRgb(), c.xyz);
    return {float(v.x), float(v.y), float(v.z)};
}

Xform Then(const Xform& a, const Xform& b) {
    Xform r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r.m[i][j] = b.m[i][0] * a.m[0][j] + b.m[i][1] * a.m[1][j] + b.m[i][2] * a.m[2][j];
    r.t = b.Point(a.t);
    r.det = a.det * b.det;
    return r;
}

Xform Rotation(int axis, double degrees) {
    const double a = degrees * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    Xform x;
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    x.m[i][i] = c;
    x.m[i][j] = -s;
    x.m[j][i] = s;
    x.m[j][j] = c;
    return x;
}

Material ToMaterial(const MgfMaterial& mm, bool& clamped) {
    Material m;
    m.two_sided = mm.sides == 2;
    Rgb d = ToRgb(mm.rd_color) * float(mm.rd);
    Rgb s = ToRgb(mm.rs_color) * float(mm.rs);
    clamped = false;
    for (int i = 0; i < 3; ++i) {
        if (d[i] < 0) d[i] = 0, clamped = true;
        if (s[i] < 0) s[i] = 0, clamped = true;
        const float sum = d[i] + s[i];
        if (sum >= kMaxReflectance) {
            d[i] *= kMaxReflectance / sum;
            s[i] *= kMaxReflectance / sum;
            clamped = true;
        }
    }
    m.diffuse = d;
    if (mm.rs > 0 && s.Max() > 0) {
        WardLobe w;
        w.specular = s;
        // Ward's alpha must be positive; MGF's alpha = 0 (a mirror) becomes very sharp.
        w.alpha_x = w.alpha_y = float(std::max(mm.alpha, 0.005));
        m.ward = w;
    }
    Rgb emit = ToRgb(mm.ed_color) * float(mm.ed / (kPi * kLuminousEfficacy));
    for (int i = 0; i < 3; ++i) {
        if (emit[i] < 0) emit[i] = 0, clamped = true;
    }
    m.emission = emit;
    return m;
}

}  // namespace wavelux::mgf
