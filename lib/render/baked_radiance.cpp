#include "render/baked_radiance.h"

#include <cmath>

#include "system/directional_radiance.h"
#include "util/math.h"

namespace wavelux {

Rgb MeanDirectionalRadiance(const RadiositySystem& system, const DirectionalRadiance& directional,
                            NodeId leaf, const Vec3& normal) {
    Vec3 t, b;
    OrthonormalBasis(normal, t, b);
    Rgb sum;
    constexpr int kSide = 4;
    for (int a = 0; a < kSide; ++a)
        for (int c = 0; c < kSide; ++c) {
            const double r2 = (a + 0.5) / kSide, phi = kTwoPi * (c + 0.5) / kSide;
            const double r = std::sqrt(r2);
            const Vec3 dir =
                t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + normal * std::sqrt(1 - r2);
            sum += directional.OutgoingRadiance(system, leaf, dir);
        }
    return sum / float(kSide * kSide);
}

}  // namespace wavelux
