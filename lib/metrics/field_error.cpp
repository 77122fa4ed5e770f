#include "metrics/field_error.h"

#include <algorithm>
#include <cmath>

#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/radiosity_system.h"
#include "util/rng.h"

namespace wavelux {

FieldError CompareField(const RadiositySystem& system, const ReferenceField& reference,
                        std::size_t samples, std::uint64_t seed) {
    const Scene& scene = system.scene();
    const SolutionField field(system);
    double area = 0;
    for (const Surface& s : scene.surfaces)
        if (!scene.materials[s.material].IsEmitter()) area += s.area;
    FieldError out;
    if (area <= 0) return out;
    double diff2 = 0, ref2 = 0, max_diff = 0, max_ref = 0;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        const Surface& s = scene.surfaces[i];
        if (scene.materials[s.material].IsEmitter()) continue;
        const int grid = std::max(4, int(std::ceil(std::sqrt(double(samples) * s.area / area))));
        Rng rng(HashSeed(seed, i, 0x6669656c64ULL));
        const double w = s.area / double(grid * grid);
        for (int a = 0; a < grid; ++a)
            for (int b = 0; b < grid; ++b) {
                const double st = (a + rng.Uniform()) / grid, tt = (b + rng.Uniform()) / grid;
                const Vec3 p = s.shape.Sample(st, std::min(tt, 0.999999));
                const Vec2 uv = s.shape.ParameterOf(p);
                const Rgb got = field.LeafRadiosityAt(i, uv.x, uv.y);
                const Rgb want = reference(i, uv.x, uv.y, p);
                for (int c = 0; c < 3; ++c) {
                    const double d = double(got[c]) - double(want[c]);
                    diff2 += w * d * d / 3;
                    ref2 += w * double(want[c]) * double(want[c]) / 3;
                    max_diff = std::max(max_diff, std::abs(d));
                    max_ref = std::max(max_ref, std::abs(double(want[c])));
                }
                ++out.samples;
            }
    }
    out.relative_l2 = ref2 > 0 ? std::sqrt(diff2 / ref2) : 0;
    out.relative_max = max_ref > 0 ? max_diff / max_ref : 0;
    return out;
}

FieldError CompareField(const RadiositySystem& system, const RadiositySystem& reference,
                        std::size_t samples, std::uint64_t seed) {
    const SolutionField ref(reference);
    return CompareField(
        system,
        [&](std::uint32_t s, double u, double v, const Vec3&) {
            return ref.LeafRadiosityAt(s, u, v);
        },
        samples, seed);
}

}  // namespace wavelux
