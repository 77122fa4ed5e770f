#include "radiance/glossy_cluster_tables.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "bsdf/hemisphere_map.h"
#include "util/log.h"
#include "util/math.h"

namespace wavelux {

int GlossyClusterTables::SphereBin(const Vec3& direction) const {
    const int m = m_;
    const int hemisphere = direction.z >= 0 ? 0 : 1;
    const Vec3 up{direction.x, direction.y, std::max(std::abs(direction.z), 1e-9)};
    const Vec2 uv = HemisphereToUnitSquare(up);
    const int i = std::clamp(int(uv.x * m), 0, m - 1), j = std::clamp(int(uv.y * m), 0, m - 1);
    return hemisphere * m * m + j * m + i;
}

void GlossyClusterTables::Build(const Hierarchy& h, std::span<const GlossySurface> surfaces) {
    built_ = true;
    const int m = m_;
    std::vector<float> unused;
    BinMeasures(m, solid_angle_, unused);
    // Which module nodes hold a table: those above a glossy surface (children come first).
    table_.assign(h.size(), kNone);
    for (NodeId node = 0; node < h.size(); ++node) {
        if (h.IsElement(node)) continue;
        double peak = 0, lobe = kPi;
        bool glossy = false;
        for (NodeId child : h.Children(node)) {
            if (h.IsElement(child)) {
                const GlossySurface& sd = surfaces[h.Surface(child)];
                if (sd.resolution == 0) continue;
                glossy = true;
                peak = std::max(peak, sd.peak);
                lobe = std::min(lobe, sd.lobe_width);
            } else if (table_[child] != kNone) {
                glossy = true;
                peak = std::max(peak, double(peak_[table_[child]]));
                lobe = std::min(lobe, double(lobe_[table_[child]]));
            }
        }
        if (!glossy) continue;
        table_[node] = std::uint32_t(node_.size());
        node_.push_back(node);
        peak_.push_back(float(peak));
        lobe_.push_back(float(lobe));
    }
    intensity_.assign(node_.size() * std::size_t(2 * m * m) * 3, 0.0f);
    max_.assign(node_.size(), 0.0f);
    // Surfaces with the same frame and grid (a tiled floor) share one projection.
    surface_projection_.assign(surfaces.size(), kNone);
    std::map<std::array<double, 7>, std::uint32_t> shared;
    for (std::uint32_t i = 0; i < surfaces.size(); ++i) {
        const GlossySurface& sd = surfaces[i];
        if (sd.resolution == 0) continue;
        const std::array<double, 7> key{double(sd.resolution), sd.frame.s.x, sd.frame.s.y,
                                        sd.frame.s.z,          sd.frame.n.x, sd.frame.n.y,
                                        sd.frame.n.z};
        const auto [it, added] = shared.emplace(key, std::uint32_t(projections_.size()));
        surface_projection_[i] = it->second;
        if (!added) continue;
        Projection p;
        const int n = sd.resolution;
        constexpr int kSub = 2;
        for (int b = 0; b < GridBins(n); ++b) {
            for (int sy = 0; sy < kSub; ++sy) {
                for (int sx = 0; sx < kSub; ++sx) {
                    const Vec3 w = sd.frame.FromLocal(BinDirection(b, n, sx, sy, kSub));
                    const int to = SphereBin(w);
                    const float weight = sd.table->projected[std::size_t(b)] / (kSub * kSub) /
                                         solid_angle_[std::size_t(to % (m * m))];
                    if (!p.to.empty() && p.from.back() == std::uint32_t(b) &&
                        p.to.back() == std::uint32_t(to)) {
                        p.weight.back() += weight;
                        continue;
                    }
                    p.from.push_back(std::uint32_t(b));
                    p.to.push_back(std::uint32_t(to));
                    p.weight.push_back(weight);
                }
            }
        }
        projections_.push_back(std::move(p));
    }
    Log::Info("glossy clusters: {} intensity tables of 2×{}² bins, {} surface projections",
              node_.size(), m, projections_.size());
}

void GlossyClusterTables::Update(const Hierarchy& h, std::span<const GlossySurface> surfaces,
                                 const DirectionalCells& cells) {
    if (node_.empty()) return;
    const std::size_t size = TableSize();
    std::fill(intensity_.begin(), intensity_.end(), 0.0f);
    std::vector<float> fine;
    // Tables in node order: a cluster's child clusters are done before it.
    for (std::size_t t = 0; t < node_.size(); ++t) {
        float* table = intensity_.data() + t * size;
        for (NodeId child : h.Children(node_[t])) {
            if (h.IsElement(child)) {
                const std::uint32_t s = h.Surface(child);
                if (surfaces[s].resolution == 0) continue;
                const Projection& p = projections_[surface_projection_[s]];
                cells.Expand(cells.slot(child), *surfaces[s].table, fine);
                const float* L = fine.data();
                const float area = h.node(child).area;
                for (std::size_t e = 0; e < p.to.size(); ++e) {
                    const float w = area * p.weight[e];
                    const float* from = L + std::size_t(p.from[e]) * 3;
                    float* to = table + std::size_t(p.to[e]) * 3;
                    for (int c = 0; c < 3; ++c) to[c] += w * from[c];
                }
            } else if (table_[child] != kNone) {
                const float* from = intensity_.data() + table_[child] * size;
                for (std::size_t k = 0; k < size; ++k) table[k] += from[k];
            }
        }
        const float area = h.node(node_[t]).area;
        max_[t] = area > 0 ? *std::max_element(table, table + size) / area : 0.0f;
    }
}

void GlossyClusterTables::Reset() {
    std::fill(intensity_.begin(), intensity_.end(), 0.0f);
    std::fill(max_.begin(), max_.end(), 0.0f);
}

Rgb GlossyClusterTables::Intensity(NodeId node, const Vec3& direction) const {
    const std::uint32_t t = Table(node);
    if (t == kNone) return {};
    const float* v = intensity_.data() + t * TableSize() + std::size_t(SphereBin(direction)) * 3;
    return {v[0], v[1], v[2]};
}

float GlossyClusterTables::MaxRadiance(NodeId node) const {
    const std::uint32_t t = Table(node);
    return t == kNone ? 0.0f : max_[t];
}

double GlossyClusterTables::Reflectance(NodeId node, double angular_size) const {
    const std::uint32_t t = Table(node);
    if (t == kNone) return 0;
    return peak_[t] * std::min(1.0, angular_size / double(lobe_[t]));
}

std::size_t GlossyClusterTables::MemoryBytes() const {
    std::size_t bytes =
        (intensity_.size() + max_.size() + peak_.size() + lobe_.size() + solid_angle_.size()) *
            sizeof(float) +
        (table_.size() + surface_projection_.size()) * sizeof(std::uint32_t) +
        node_.size() * sizeof(NodeId);
    for (const Projection& p : projections_)
        bytes +=
            (p.from.size() + p.to.size()) * sizeof(std::uint32_t) + p.weight.size() * sizeof(float);
    return bytes;
}

}  // namespace wavelux
