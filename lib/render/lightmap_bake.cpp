#include "render/lightmap_bake.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "render/baked_radiance.h"
#include "render/conforming_mesh.h"
#include "render/point_gather.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"
#include "util/interrupter.h"
#include "util/math.h"
#include "util/rng.h"

namespace wavelux {

BakedLightmaps BakeLightmaps(const RadiositySystem& system, const LightmapSettings& settings,
                             const PointGather* gather, std::uint64_t seed,
                             Interrupter* interrupter) {
    const Scene& scene = system.scene();
    const Hierarchy& h = system.hierarchy();
    BakedLightmaps out;
    out.atlas = LayOutLightmaps(scene, settings);
    const LightmapAtlas& atlas = out.atlas;
    for (const LightmapPage& p : atlas.pages) out.pages.emplace_back(p.width, p.height);
    const SolutionField field(system, DisplayExtraLevels(system));
    const DirectionalRadiance* directional = system.directional();
    const int grid = std::max(1, int(std::ceil(std::sqrt(double(std::max(1, settings.spp))))));
    const int g = atlas.gutter;
    ProgressTask progress(interrupter, "Lightmap", scene.surfaces.size());
    tbb::parallel_for(std::size_t(0), scene.surfaces.size(), [&](std::size_t si) {
        const std::uint32_t s = std::uint32_t(si);
        const Polygon& shape = scene.surfaces[s].shape;
        const LightmapChart& c = atlas.charts[s];
        Image& page = out.pages[c.page];
        const bool glossy = directional && directional->IsDirectional(s);
        Rng rng(seed, s);
        GatherCounts counts;
        NodeId mean_leaf = kNoNode;
        Rgb mean;
        for (int j = c.y; j < c.y + c.height; ++j) {
            for (int i = c.x; i < c.x + c.width; ++i) {
                Rgb sum;
                for (int a = 0; a < grid; ++a)
                    for (int b = 0; b < grid; ++b) {
                        const double tx = i + (a + (grid > 1 ? rng.Uniform() : 0.5)) / grid;
                        const double ty = j + (b + (grid > 1 ? rng.Uniform() : 0.5)) / grid;
                        double u = std::clamp((tx - c.x) / c.width, 0.0, 1.0);
                        double v = std::clamp((ty - c.y) / c.height, 0.0, 1.0);
                        if (shape.count == 3 && u + v > 1) {
                            // Past a triangle's diagonal: its nearest point on the diagonal.
                            const double d = 0.5 * (u + v - 1);
                            u = std::clamp(u - d, 0.0, 1.0), v = std::clamp(v - d, 0.0, 1.0);
                        }
                        Rgb l = gather ? gather->Diffuse(s, shape.At(u, v), rng, counts)
                                       : field.RadiosityAt(s, u, v) * float(kInvPi);
                        if (glossy) {
                            // One leaf's mean holds for all its texels: computed once per leaf
                            // met in a row.
                            const NodeId leaf = h.Locate(s, u, v);
                            if (leaf != mean_leaf) {
                                mean_leaf = leaf;
                                mean = MeanDirectionalRadiance(system, *directional, leaf,
                                                               scene.surfaces[s].normal);
                            }
                            l += mean;
                        }
                        sum += l;
                    }
                page.at(i, j) = sum / float(grid * grid);
            }
        }
        // The gutter repeats the nearest edge texel.
        for (int j = c.y - g; j < c.y + c.height + g; ++j)
            for (int i = c.x - g; i < c.x + c.width + g; ++i) {
                const int ci = std::clamp(i, c.x, c.x + c.width - 1);
                const int cj = std::clamp(j, c.y, c.y + c.height - 1);
                if (ci != i || cj != j) page.at(i, j) = page.at(ci, cj);
            }
        progress.Advance();
    });
    return out;
}

}  // namespace wavelux
