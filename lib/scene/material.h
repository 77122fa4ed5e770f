#pragma once
// Surface materials: diffuse reflectance, emitted radiance, sidedness and at most one glossy
// lobe. The glossy parameters are kept here for the radiance module; the radiosity core uses
// only the diffuse part.

#include <optional>
#include <string>

#include "geometry/vec.h"
#include "util/error.h"
#include "util/rgb.h"

namespace wavelux {

// Modified Phong lobe: f = Ks (n+2)/(2π) cos^n(α).
// The largest Phong exponent a material may have (a lobe about 0.1° wide).
inline constexpr float kMaxPhongExponent = 1e6f;

struct PhongLobe {
    Rgb specular;
    float exponent = 1;
};

// Ward lobe (isotropic when alpha_x == alpha_y), tangent gives the alpha_x direction.
struct WardLobe {
    Rgb specular;
    float alpha_x = 0.2f, alpha_y = 0.2f;
    Vec3 tangent{1, 0, 0};
};

// Trowbridge–Reitz (GGX) conductor with normal-incidence reflectance and roughness α.
struct GgxLobe {
    Rgb reflectance;
    float roughness = 0.5f;
};

// A broad lobe leaning toward the mirror direction whose directional albedo is exactly its
// reflectance for every direction: f = ρ_g (1 − wi_t · wo_t) / π, wi_t and wo_t the
// directions' tangential parts. Reciprocal and non-negative; the one glossy model here whose
// white furnace has a closed form, L = L_e / (1 − ρ_d − ρ_g).
struct ConstantAlbedoLobe {
    Rgb reflectance;
};

struct Material {
    std::string name;
    Rgb diffuse;   // ρ per channel, each in [0, 1)
    Rgb emission;  // emitted radiance L_e per channel, ≥ 0
    bool two_sided = false;
    std::optional<PhongLobe> phong;
    std::optional<WardLobe> ward;
    std::optional<GgxLobe> ggx;
    std::optional<ConstantAlbedoLobe> constant_albedo;
    SourceLocation origin;  // where it was defined

    bool IsEmitter() const { return !emission.IsBlack(); }
    bool IsGlossy() const { return phong || ward || ggx || constant_albedo; }
    void ClearLobes() {
        phong.reset();
        ward.reset();
        ggx.reset();
        constant_albedo.reset();
    }
};

// Throws SceneError at the material's origin if a value is outside its physical range.
void ValidateMaterial(const Material& m);

}  // namespace wavelux
