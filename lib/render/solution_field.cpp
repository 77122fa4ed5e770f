#include "render/solution_field.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "system/radiosity_system.h"

namespace wavelux {

int DisplayExtraLevels(const RadiositySystem& system) {
    return system.basis().order() > 1 ? 2 : 0;
}
namespace {
// Probe directions into the cells around a grid vertex, in parameter space. Quads: the four
// diagonals.
constexpr double kQuadProbes[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
// The triangle directions lie between the lattice edges (1,0), (0,1), (−1,1), (−1,0), (0,−1),
// (1,−1), so each probe lands inside one of the six lattice triangles around the vertex.
constexpr double kTriProbeDirs[6][2] = {{1, 1}, {-1, 2}, {-2, 1}, {-1, -1}, {1, -2}, {2, -1}};
}  // namespace

SolutionField::SolutionField(const RadiositySystem& system, int extra_levels)
    : SolutionField(system, system.solution().B, extra_levels) {}

SolutionField::SolutionField(const RadiositySystem& system, const std::vector<float>& coefficients,
                             int extra_levels)
    : system_(system), coefficients_(coefficients) {
    const Hierarchy& h = system.hierarchy();
    levels_.resize(h.surface_count());
    for (std::uint32_t s = 0; s < h.surface_count(); ++s)
        levels_[s] = std::min(14, h.MaxLevel(s) + extra_levels);
    // Precompute the vertex grids (in parallel over surfaces) while they stay small.
    constexpr std::size_t kMaxCachedVertices = std::size_t(1) << 22;
    vertex_cache_.resize(h.surface_count());
    tbb::parallel_for(std::uint32_t(0), std::uint32_t(h.surface_count()), [&](std::uint32_t s) {
        const int n = 1 << levels_[s];
        const std::size_t count = std::size_t(n + 1) * std::size_t(n + 1);
        if (count > kMaxCachedVertices) return;
        std::vector<Rgb> grid(count);
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) grid[std::size_t(j) * (n + 1) + i] = VertexValue(s, i, j);
        vertex_cache_[s] = std::move(grid);
    });
}

Rgb SolutionField::CachedVertex(std::uint32_t surface, int i, int j) const {
    const std::vector<Rgb>& grid = vertex_cache_[surface];
    if (grid.empty()) return VertexValue(surface, i, j);
    const int n = 1 << levels_[surface];
    i = std::clamp(i, 0, n);
    j = std::clamp(j, 0, n);
    return grid[std::size_t(j) * (n + 1) + i];
}

Rgb SolutionField::EvaluateLeaf(std::uint32_t surface, double u, double v, double probe_u,
                                double probe_v) const {
    const Hierarchy& h = system_.hierarchy();
    const int m = system_.solution().basis_size;
    const std::size_t stride = std::size_t(system_.solution().stride());
    const Basis& basis = system_.basis();
    // Locate the leaf with the probe point, then evaluate that leaf's expansion at (u, v),
    // mapped into the leaf's own parameters along the same path.
    NodeId id = surface;
    const int count = h.shape(surface).count;
    double pu = probe_u, pv = probe_v, eu = u, ev = v;
    while (h.node(id).child_count == 4) {
        const auto kids = h.Children(id);
        int chosen = -1;
        for (int c = 0; c < 4 && chosen < 0; ++c) {
            double cu = pu, cv = pv;
            if (Hierarchy::ToChildParameter(count, c, cu, cv)) {
                chosen = c;
                pu = cu, pv = cv;
            }
        }
        if (chosen < 0) break;
        // Same affine child map for the evaluation point (it may fall slightly outside).
        double tu = eu, tv = ev;
        double ou = 0, ov = 0, xu = 1, xv = 0, yu = 0, yv = 1;
        Hierarchy::FromChildParameter(count, chosen, ou, ov);
        Hierarchy::FromChildParameter(count, chosen, xu, xv);
        Hierarchy::FromChildParameter(count, chosen, yu, yv);
        // child→parent map: P = O + U·(X−O) + V·(Y−O); invert the 2×2 system.
        const double a = xu - ou, b = yu - ou, c = xv - ov, d = yv - ov;
        const double det = a * d - b * c;
        const double ru = tu - ou, rv = tv - ov;
        eu = (d * ru - b * rv) / det;
        ev = (a * rv - c * ru) / det;
        id = kids[chosen];
    }
    Rgb out;
    for (int ch = 0; ch < 3; ++ch) {
        const std::span<const float> c{coefficients_.data() + id * stride + std::size_t(ch * m),
                                       std::size_t(m)};
        out[ch] = float(basis.Evaluate(count, c, eu, ev));
    }
    return out;
}

Rgb SolutionField::LeafRadiosityAt(std::uint32_t surface, double u, double v) const {
    return EvaluateLeaf(surface, u, v, u, v);
}

Rgb SolutionField::VertexValue(std::uint32_t surface, int i, int j) const {
    const int n = 1 << levels_[surface];
    const bool tri = system_.hierarchy().shape(surface).count == 3;
    const double u = double(i) / n, v = double(j) / n;
    const double delta = 0.25 / n;
    Rgb sum;
    int count = 0;
    const int probes = tri ? 6 : 4;
    for (int k = 0; k < probes; ++k) {
        const double du = tri ? kTriProbeDirs[k][0] / 3.0 : kQuadProbes[k][0];
        const double dv = tri ? kTriProbeDirs[k][1] / 3.0 : kQuadProbes[k][1];
        const double pu = u + delta * du, pv = v + delta * dv;
        if (pu < 0 || pv < 0 || pu > 1 || pv > 1 || (tri && pu + pv > 1)) continue;
        sum += EvaluateLeaf(surface, u, v, pu, pv);
        ++count;
    }
    if (count == 0) return LeafRadiosityAt(surface, u, v);
    return sum / float(count);
}

Rgb SolutionField::RadiosityAt(std::uint32_t surface, double u, double v) const {
    const int n = 1 << levels_[surface];
    const bool tri = system_.hierarchy().shape(surface).count == 3;
    u = std::clamp(u, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0);
    const int i = std::min(int(u * n), n - 1), j = std::min(int(v * n), n - 1);
    const float fu = float(u * n - i), fv = float(v * n - j);
    if (!tri) {
        return CachedVertex(surface, i, j) * ((1 - fu) * (1 - fv)) +
               CachedVertex(surface, i + 1, j) * (fu * (1 - fv)) +
               CachedVertex(surface, i + 1, j + 1) * (fu * fv) +
               CachedVertex(surface, i, j + 1) * ((1 - fu) * fv);
    }
    if (fu + fv <= 1) {
        return CachedVertex(surface, i, j) * (1 - fu - fv) + CachedVertex(surface, i + 1, j) * fu +
               CachedVertex(surface, i, j + 1) * fv;
    }
    return CachedVertex(surface, i + 1, j + 1) * (fu + fv - 1) +
           CachedVertex(surface, i, j + 1) * (1 - fu) + CachedVertex(surface, i + 1, j) * (1 - fv);
}

}  // namespace wavelux
