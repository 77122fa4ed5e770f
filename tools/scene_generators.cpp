#include "scene_generators.h"

#include <cmath>

#include "util/rng.h"

namespace wavelux::tools {

Scene RandomTrianglesScene(std::size_t triangles, std::uint64_t seed) {
    Scene s;
    s.source = "generated:random-triangles";
    Material wall;
    wall.name = "wall";
    wall.diffuse = Rgb(0.6f);
    const auto w = s.AddMaterial(wall);
    Material lamp;
    lamp.name = "lamp";
    lamp.emission = Rgb(10.0f);
    const auto l = s.AddMaterial(lamp);
    const SourceLocation at{s.source, 0, {}};
    const double L = 10;
    // Room walls facing inward.
    s.AddPolygon({{0, 0, 0}, {0, 0, L}, {L, 0, L}, {L, 0, 0}}, w, "floor", at);
    s.AddPolygon({{0, L, 0}, {L, L, 0}, {L, L, L}, {0, L, L}}, w, "ceiling", at);
    s.AddPolygon({{0, 0, 0}, {0, L, 0}, {0, L, L}, {0, 0, L}}, w, "wall_x0", at);
    s.AddPolygon({{L, 0, 0}, {L, 0, L}, {L, L, L}, {L, L, 0}}, w, "wall_x1", at);
    s.AddPolygon({{0, 0, L}, {0, L, L}, {L, L, L}, {L, 0, L}}, w, "wall_z1", at);
    s.AddPolygon({{0, 0, 0}, {L, 0, 0}, {L, L, 0}, {0, L, 0}}, w, "wall_z0", at);
    s.AddPolygon({{4, L - 0.01, 4}, {6, L - 0.01, 4}, {6, L - 0.01, 6}, {4, L - 0.01, 6}}, l,
                 "lamp", at);
    Rng rng(seed);
    // Side length so the triangles together cover about 3 room volumes' worth of area
    // (mean free path comparable to the room size).
    const double side = std::sqrt(3.0 * 6 * L * L / double(std::max<std::size_t>(triangles, 1)));
    for (std::size_t i = 0; i < triangles; ++i) {
        const Vec3 c{1 + 8 * rng.Uniform(), 1 + 8 * rng.Uniform(), 1 + 8 * rng.Uniform()};
        auto jitter = [&]() {
            return Vec3{(rng.Uniform() - 0.5) * side, (rng.Uniform() - 0.5) * side,
                        (rng.Uniform() - 0.5) * side};
        };
        s.AddPolygon({c + jitter(), c + jitter(), c + jitter()}, w, "shard", at);
    }
    s.Finalize();
    return s;
}

}  // namespace wavelux::tools
