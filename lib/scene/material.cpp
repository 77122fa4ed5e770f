#include "scene/material.h"

#include <fmt/format.h>

namespace wavelux {
namespace {
void CheckReflectance(const Material& m, const Rgb& c, const char* what) {
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(c[i]) || c[i] < 0.0f || c[i] >= 1.0f) {
            throw SceneError(
                m.origin, fmt::format("material '{}': {} [{}, {}, {}] must lie in [0, 1)", m.name,
                                      what, c.r, c.g, c.b));
        }
    }
}
}  // namespace

void ValidateMaterial(const Material& m) {
    CheckReflectance(m, m.diffuse, "diffuse reflectance");
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(m.emission[i]) || m.emission[i] < 0.0f) {
            throw SceneError(m.origin,
                             fmt::format("material '{}': emission [{}, {}, {}] must be "
                                         "finite and non-negative",
                                         m.name, m.emission.r, m.emission.g, m.emission.b));
        }
    }
    int lobes =
        int(bool(m.phong)) + int(bool(m.ward)) + int(bool(m.ggx)) + int(bool(m.constant_albedo));
    if (lobes > 1) {
        throw SceneError(m.origin,
                         fmt::format("material '{}': at most one glossy lobe is allowed", m.name));
    }
    if (m.phong) {
        CheckReflectance(m, m.phong->specular, "phong specular");
        CheckReflectance(m, m.diffuse + m.phong->specular, "diffuse + phong specular");
        if (!(m.phong->exponent >= 0 && m.phong->exponent <= kMaxPhongExponent))
            throw SceneError(
                m.origin, fmt::format("material '{}': phong exponent {} must be in [0, {}]", m.name,
                                      m.phong->exponent, kMaxPhongExponent));
    }
    if (m.ward) {
        CheckReflectance(m, m.ward->specular, "ward specular");
        if (!(m.ward->alpha_x > 0 && m.ward->alpha_x <= 1) ||
            !(m.ward->alpha_y > 0 && m.ward->alpha_y <= 1))
            throw SceneError(m.origin,
                             fmt::format("material '{}': ward alphas {} and {} must be in (0, 1]",
                                         m.name, m.ward->alpha_x, m.ward->alpha_y));
    }
    if (m.constant_albedo) {
        CheckReflectance(m, m.constant_albedo->reflectance, "constant_albedo reflectance");
        CheckReflectance(m, m.diffuse + m.constant_albedo->reflectance,
                         "diffuse + constant_albedo reflectance");
    }
    if (m.ggx) {
        CheckReflectance(m, m.ggx->reflectance, "ggx reflectance");
        if (!(m.ggx->roughness > 0) || !(m.ggx->roughness <= 1))
            throw SceneError(
                m.origin, fmt::format("material '{}': ggx roughness {} must be in (0, 1]", m.name,
                                      m.ggx->roughness));
    }
}

}  // namespace wavelux
