#include "bsdf/energy.h"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "bsdf/brdf.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/math.h"

namespace wavelux {
namespace {
constexpr int kSamples = 16384;
constexpr double kStep = 5;  // degrees between checked directions
}  // namespace

void CheckEnergyConservation(const Material& m) {
    if (!m.IsGlossy()) return;  // diffuse: ρ_d < 1 is checked at load
    const Brdf brdf = Brdf::FromMaterial(m);
    const double max_theta = m.ward ? 45 : 85;
    const bool anisotropic = m.ward && m.ward->alpha_x != m.ward->alpha_y;
    for (double theta = 0; theta <= max_theta + 1e-9; theta += kStep) {
        for (double phi : anisotropic ? std::vector<double>{0, 45, 90} : std::vector<double>{0}) {
            const double t = theta * kPi / 180, p = phi * kPi / 180;
            const Vec3 wo{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
            const AlbedoEstimate a = brdf.EstimateDirectionalAlbedo(wo, kSamples, 0x656e6572);
            for (int c = 0; c < 3; ++c) {
                if (a.mean[c] - 3 * a.standard_error[c] < 1) continue;
                throw SceneError(
                    m.origin,
                    fmt::format("material '{}' reflects more light than it receives: diffuse "
                                "plus glossy albedo {:.3f} at {:g}° from the normal (it must "
                                "stay below 1 from every direction)",
                                m.name, a.mean[c], theta));
            }
        }
    }
}

void CheckEnergyConservation(const Scene& scene) {
    std::vector<char> used(scene.materials.size(), 0);
    for (const Surface& s : scene.surfaces) used[s.material] = 1;
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
        if (used[i]) CheckEnergyConservation(scene.materials[i]);
}

}  // namespace wavelux
