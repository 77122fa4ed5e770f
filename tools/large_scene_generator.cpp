#include "large_scene_generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "util/error.h"
#include "util/rng.h"

namespace wavelux::tools {

LargeSceneKind ParseLargeSceneKind(std::string_view name) {
    if (name == "cubes") return LargeSceneKind::Cubes;
    if (name == "city") return LargeSceneKind::City;
    if (name == "forest") return LargeSceneKind::Forest;
    if (name == "spheres") return LargeSceneKind::Spheres;
    throw SettingsError("unknown scene kind '" + std::string(name) +
                        "' (available: cubes, city, forest, spheres)");
}

namespace {

Material Diffuse(const std::string& name, Rgb rho) {
    Material m;
    m.name = name;
    m.diffuse = rho;
    return m;
}

class Builder {
  public:
    explicit Builder(Scene& scene) : scene_(scene) {}

    // A quad split into n×n quads (counter-clockwise a, b, c, d seen from the front).
    void Patch(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int n, std::uint32_t mat,
               const std::string& name) {
        auto at = [&](double u, double v) {
            return a * ((1 - u) * (1 - v)) + b * (u * (1 - v)) + c * (u * v) + d * ((1 - u) * v);
        };
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double u0 = double(i) / n, u1 = double(i + 1) / n;
                const double v0 = double(j) / n, v1 = double(j + 1) / n;
                scene_.AddPolygon({at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)}, mat, name, {});
            }
    }

    // A box from its centre, half extents and a rotation about y; faces outward, each split
    // n×n; the bottom face is left out when `open_bottom`.
    void Box(const Vec3& c, const Vec3& h, double angle, int n, bool open_bottom, std::uint32_t mat,
             const std::string& name) {
        const double ca = std::cos(angle), sa = std::sin(angle);
        auto p = [&](double x, double y, double z) {
            return c + Vec3{ca * x * h.x + sa * z * h.z, y * h.y, -sa * x * h.x + ca * z * h.z};
        };
        Patch(p(-1, 1, -1), p(-1, 1, 1), p(1, 1, 1), p(1, 1, -1), n, mat, name);      // top
        Patch(p(-1, -1, 1), p(1, -1, 1), p(1, 1, 1), p(-1, 1, 1), n, mat, name);      // +z
        Patch(p(1, -1, -1), p(-1, -1, -1), p(-1, 1, -1), p(1, 1, -1), n, mat, name);  // −z
        Patch(p(1, -1, 1), p(1, -1, -1), p(1, 1, -1), p(1, 1, 1), n, mat, name);      // +x
        Patch(p(-1, -1, -1), p(-1, -1, 1), p(-1, 1, 1), p(-1, 1, -1), n, mat, name);  // −x
        if (!open_bottom)
            Patch(p(-1, -1, -1), p(1, -1, -1), p(1, -1, 1), p(-1, -1, 1), n, mat, name);
    }

    // A faceted ellipsoid: `rings` latitude bands × `segments` longitudes, quads with
    // triangles at the poles, normals outward.
    void Ellipsoid(const Vec3& c, const Vec3& r, int rings, int segments, std::uint32_t mat,
                   const std::string& name) {
        auto p = [&](int i, int j) {
            const double theta = std::numbers::pi * i / rings;
            const double phi = 2 * std::numbers::pi * j / segments;
            return c + Vec3{r.x * std::sin(theta) * std::cos(phi), r.y * std::cos(theta),
                            r.z * std::sin(theta) * std::sin(phi)};
        };
        for (int i = 0; i < rings; ++i)
            for (int j = 0; j < segments; ++j) {
                const Vec3 a = p(i, j), b = p(i + 1, j), cc = p(i + 1, j + 1), d = p(i, j + 1);
                // Counter-clockwise seen from outside: a → d → cc → b.
                if (i == 0)
                    scene_.AddPolygon({a, cc, b}, mat, name, {});
                else if (i == rings - 1)
                    scene_.AddPolygon({a, d, b}, mat, name, {});
                else
                    scene_.AddPolygon({a, d, cc, b}, mat, name, {});
            }
    }

  private:
    Scene& scene_;
};

}  // namespace

Scene GenerateLargeScene(LargeSceneKind kind, std::size_t polygons, std::uint64_t seed,
                         bool glossy) {
    Scene scene;
    Rng rng(HashSeed(seed, std::uint64_t(kind), 0x67656eULL));
    Builder b(scene);
    const std::uint32_t ground = scene.AddMaterial(Diffuse("ground", Rgb(0.45f, 0.43f, 0.40f)));
    const std::uint32_t sky = [&] {
        Material m;
        m.name = "sky";
        m.emission = Rgb(4.0f, 4.0f, 3.8f);
        return scene.AddMaterial(m);
    }();
    std::uint32_t palette[4];
    const Rgb colours[4] = {
        {0.7f, 0.68f, 0.62f}, {0.55f, 0.3f, 0.25f}, {0.3f, 0.45f, 0.25f}, {0.35f, 0.4f, 0.6f}};
    for (int i = 0; i < 4; ++i)
        palette[i] = scene.AddMaterial(Diffuse("object" + std::to_string(i), colours[i]));
    if (glossy) {
        auto add_lobe = [&](std::uint32_t id, float ks, float exponent) {
            Material& m = scene.materials[id];
            for (int c = 0; c < 3; ++c) m.diffuse[c] = std::min(m.diffuse[c], 0.8f - ks);
            m.phong = PhongLobe{Rgb(ks), exponent};
        };
        add_lobe(ground, 0.25f, 30.0f);
        for (const std::uint32_t p : palette) add_lobe(p, 0.15f, 10.0f);
    }

    // Size the site so objects keep a similar spacing whatever the count.
    const std::size_t budget = std::max<std::size_t>(polygons, 64);
    const int ground_n = std::clamp(int(std::sqrt(double(budget) / 16.0)), 1, 64);
    std::size_t left = budget - std::size_t(ground_n) * ground_n;
    std::size_t per_object = 5;
    switch (kind) {
        case LargeSceneKind::Cubes:
            per_object = 6;
            break;
        case LargeSceneKind::City:
            per_object = 5 * 4;
            break;
        case LargeSceneKind::Forest:
            per_object = 4 + 8 * 6;
            break;
        case LargeSceneKind::Spheres:
            per_object = 12 * 8;
            break;
    }
    const std::size_t objects = std::max<std::size_t>(1, left / per_object);
    const int grid = int(std::ceil(std::sqrt(double(objects))));
    const double spacing = 4.0, half = 0.5 * grid * spacing;
    b.Patch({-half, 0, half}, {half, 0, half}, {half, 0, -half}, {-half, 0, -half}, ground_n,
            ground, "ground");
    double top = 0;
    for (std::size_t o = 0; o < objects; ++o) {
        const int gx = int(o % std::size_t(grid)), gz = int(o / std::size_t(grid));
        const double cx = -half + spacing * (gx + 0.5) + spacing * 0.3 * (rng.Uniform() - 0.5);
        const double cz = -half + spacing * (gz + 0.5) + spacing * 0.3 * (rng.Uniform() - 0.5);
        const std::uint32_t mat = palette[rng.Next() % 4];
        const std::string name = "object" + std::to_string(o);
        switch (kind) {
            case LargeSceneKind::Cubes: {
                const double s = 0.4 + 0.8 * rng.Uniform();
                const double y = s + 3.0 * rng.Uniform();
                b.Box({cx, y, cz}, {s, s, s}, 2 * std::numbers::pi * rng.Uniform(), 1, false, mat,
                      name);
                top = std::max(top, y + s);
                break;
            }
            case LargeSceneKind::City: {
                const double w = 1.2 + 0.5 * rng.Uniform(),
                             h = 2 + 10 * rng.Uniform() * rng.Uniform();
                b.Box({cx, h, cz}, {w, h, w}, 0, 2, true, mat, name);
                top = std::max(top, 2 * h);
                break;
            }
            case LargeSceneKind::Forest: {
                const double trunk = 1 + rng.Uniform(), crown = 0.9 + 0.6 * rng.Uniform();
                b.Box({cx, 0.5 * trunk, cz}, {0.12, 0.5 * trunk, 0.12}, rng.Uniform(), 1, true,
                      palette[1], name + "_trunk");
                b.Ellipsoid({cx, trunk + crown, cz}, {crown, 1.3 * crown, crown}, 6, 8, palette[2],
                            name + "_crown");
                top = std::max(top, trunk + 2.3 * crown);
                break;
            }
            case LargeSceneKind::Spheres: {
                const double r = 0.6 + 1.1 * rng.Uniform();
                b.Ellipsoid({cx, r, cz}, {r, r, r}, 8, 12, mat, name);
                top = std::max(top, 2 * r);
                break;
            }
        }
    }
    // The sky: one emitter over the middle of the site, facing down.
    const double sky_y = top + 0.25 * half + 2, sky_half = 0.7 * half;
    scene.AddPolygon({{-sky_half, sky_y, -sky_half},
                      {sky_half, sky_y, -sky_half},
                      {sky_half, sky_y, sky_half},
                      {-sky_half, sky_y, sky_half}},
                     sky, "sky", {});
    scene.camera.eye = {1.1 * half, 0.6 * (top + half), 1.4 * half};
    scene.camera.target = {0, 0.3 * top, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 50;
    scene.has_camera = true;
    scene.Finalize();
    return scene;
}

}  // namespace wavelux::tools
