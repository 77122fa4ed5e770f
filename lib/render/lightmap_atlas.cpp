#include "render/lightmap_atlas.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "scene/scene.h"
#include "util/error.h"

namespace wavelux {
namespace {

// The lengths a surface's parameter axes span: u along v0 → v1, v along v0 → v3 (quads; the
// longer of each pair of opposite edges) or v0 → v2 (triangles).
Vec2 AxisLengths(const Polygon& p) {
    if (p.count == 4)
        return {std::max(Length(p.v[1] - p.v[0]), Length(p.v[2] - p.v[3])),
                std::max(Length(p.v[3] - p.v[0]), Length(p.v[2] - p.v[1]))};
    return {Length(p.v[1] - p.v[0]), Length(p.v[2] - p.v[0])};
}

int Texels(double length, double density, int most) {
    return std::clamp(int(std::ceil(length * density - 1e-9)), 1, most);
}

// Shelf-packs the charts in `order` into pages: rows left to right, a new row when one is
// full, a new page when the rows reach page_size; the page width is that of the square that
// would hold all charts.
LightmapAtlas Pack(std::vector<LightmapChart> charts, const std::vector<std::uint32_t>& order,
                   int g, int page_size) {
    double total = 0;
    int widest = 0;
    for (const LightmapChart& c : charts) {
        total += double(c.width + 2 * g) * double(c.height + 2 * g);
        widest = std::max(widest, c.width + 2 * g);
    }
    int width = std::max(widest, int(std::ceil(std::sqrt(total * 1.1))));
    width = std::min(page_size, (width + 3) / 4 * 4);

    LightmapAtlas atlas;
    atlas.gutter = g;
    std::uint32_t page = 0;
    int x = 0, y = 0, row = 0;
    for (std::uint32_t s : order) {
        LightmapChart& c = charts[s];
        const int w = c.width + 2 * g, h = c.height + 2 * g;
        if (x + w > width) x = 0, y += row, row = 0;
        if (y + h > page_size) {
            atlas.pages.push_back({width, page_size});
            ++page, x = 0, y = 0, row = 0;
        }
        c.page = page;
        c.x = x + g;
        c.y = y + g;
        x += w;
        row = std::max(row, h);
    }
    atlas.pages.push_back({width, std::max(4, (y + row + 3) / 4 * 4)});
    atlas.charts = std::move(charts);
    return atlas;
}

}  // namespace

Vec2 LightmapAtlas::TexelPosition(std::uint32_t s, double u, double v) const {
    const LightmapChart& c = charts[s];
    return {c.x + u * c.width, c.y + v * c.height};
}

Vec2 LightmapAtlas::TexCoord(std::uint32_t s, double u, double v) const {
    const Vec2 t = TexelPosition(s, u, v);
    const LightmapPage& p = pages[charts[s].page];
    return {t.x / p.width, t.y / p.height};
}

std::uint64_t AutoLightmapTexels(const Scene& scene) {
    return std::max<std::uint64_t>(std::uint64_t(1) << 20, 100 * scene.surfaces.size());
}

std::uint64_t LightmapAtlas::Texels() const {
    std::uint64_t n = 0;
    for (const LightmapPage& p : pages) n += std::uint64_t(p.width) * std::uint64_t(p.height);
    return n;
}

LightmapAtlas LayOutLightmaps(const Scene& scene, const LightmapSettings& settings) {
    const std::size_t k = scene.surfaces.size();
    const int g = settings.gutter;
    const std::uint64_t texels = settings.texels > 0 ? settings.texels : AutoLightmapTexels(scene);
    if (g < 0) throw SettingsError("lightmap gutter must be ≥ 0");
    if (settings.page_size < 16)
        throw SettingsError("lightmap pages must be at least 16 texels wide");
    const std::uint64_t least = std::uint64_t(k) * std::uint64_t((1 + 2 * g) * (1 + 2 * g));
    if (texels < least)
        throw SettingsError("a lightmap of " + std::to_string(texels) + " texels cannot hold " +
                            std::to_string(k) + " charts (at least " + std::to_string(least) +
                            " texels with their gutters)");
    const int most = settings.page_size - 2 * g;
    if (most < 1) throw SettingsError("the lightmap gutter leaves no room on a page");

    std::vector<Vec2> axes(k);
    double rect_area = 0;
    for (std::size_t s = 0; s < k; ++s) {
        axes[s] = AxisLengths(scene.surfaces[s].shape);
        rect_area += axes[s].x * axes[s].y;
    }
    // Order: surface groups in order of first appearance, tallest charts first within a group.
    std::unordered_map<std::string, std::size_t> group_of;
    std::vector<std::size_t> group(k);
    for (std::size_t s = 0; s < k; ++s)
        group[s] =
            group_of.try_emplace(scene.surfaces[s].name.str(), group_of.size()).first->second;
    std::vector<std::uint32_t> order(k);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        if (group[a] != group[b]) return group[a] < group[b];
        return axes[a].y > axes[b].y;
    });

    // Density: the budget over the charts' parameter rectangles, lowered until the packed
    // pages (with gutters, rounding and shelf waste) fit it.
    const double budget = double(texels);
    double density = rect_area > 0 ? std::sqrt(budget / rect_area) : 1.0;
    std::vector<LightmapChart> charts(k);
    LightmapAtlas atlas;
    for (int attempt = 0; attempt < 40; ++attempt) {
        for (std::size_t s = 0; s < k; ++s) {
            charts[s].width = Texels(axes[s].x, density, most);
            charts[s].height = Texels(axes[s].y, density, most);
        }
        atlas = Pack(charts, order, g, settings.page_size);
        atlas.texels_per_metre = density;
        const double used = double(atlas.Texels());
        if (used <= budget) break;
        density *= std::clamp(std::sqrt(budget / used) * 0.99, 0.5, 0.99);
    }
    if (double(atlas.Texels()) > budget)
        throw SettingsError("a lightmap of " + std::to_string(texels) +
                            " texels cannot hold the charts of " + std::to_string(k) +
                            " surfaces with their gutters; raise --lightmap-texels");
    return atlas;
}

}  // namespace wavelux
