#include "render/conforming_mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "render/baked_radiance.h"
#include "render/solution_field.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/math.h"

namespace wavelux {
namespace {

// Grids finer than 2^30 cells per side would overflow the 64-bit point keys below; the
// refiner's minimum area stops far above that.
constexpr int kMaxGridLevel = 30;

// A point of a surface's parameter grid of N cells per side: (u, v) = (i, j) / N.
struct GridPoint {
    std::int64_t i = 0, j = 0;
};

// The parameter grid of one input surface and the geometry of its edges. Edge e runs from
// corner e to corner (e + 1) mod count; t ∈ [0, 1] is the parameter along it.
class SurfaceGrid {
  public:
    SurfaceGrid(const Polygon& shape, int level)
        : shape_(shape), count_(shape.count), n_(std::int64_t(1) << level) {}

    std::int64_t n() const { return n_; }
    int count() const { return count_; }
    std::uint64_t Key(const GridPoint& p) const { return std::uint64_t(p.i * (n_ + 1) + p.j); }

    // Bit mask of the surface edges the grid point lies on.
    unsigned Edges(const GridPoint& p) const {
        unsigned m = 0;
        if (p.j == 0) m |= 1;
        if (count_ == 4) {
            if (p.i == n_) m |= 2;
            if (p.j == n_) m |= 4;
            if (p.i == 0) m |= 8;
        } else {
            if (p.i + p.j == n_) m |= 2;
            if (p.i == 0) m |= 4;
        }
        return m;
    }
    // Parameter along surface edge `e` of a grid point on it (exact: a dyadic fraction).
    double EdgeParameter(int e, const GridPoint& p) const {
        const double n = double(n_);
        switch (count_ == 4 ? e : (e == 0 ? 0 : e + 4)) {
            case 0:
                return double(p.i) / n;
            case 1:
                return double(p.j) / n;
            case 2:
                return double(n_ - p.i) / n;
            case 3:
                return double(n_ - p.j) / n;
            case 5:
                return double(p.j) / n;  // triangle edge 1: v1 → v2
            default:
                return double(n_ - p.j) / n;  // triangle edge 2: v2 → v0
        }
    }
    // Surface parameter of the point at `t` along edge `e`.
    Vec2 EdgePoint(int e, double t) const {
        if (count_ == 4) {
            switch (e) {
                case 0:
                    return {t, 0};
                case 1:
                    return {1, t};
                case 2:
                    return {1 - t, 1};
                default:
                    return {0, 1 - t};
            }
        }
        switch (e) {
            case 0:
                return {t, 0};
            case 1:
                return {1 - t, t};
            default:
                return {0, 1 - t};
        }
    }
    // Position of the point at `t` along edge `e`, computed from the edge alone (its end points
    // in a canonical order), so a surface sharing the edge gets the same floats.
    Vec3f EdgePosition(int e, double t) const {
        const Vec3& a = shape_.v[std::size_t(e)];
        const Vec3& b = shape_.v[std::size_t((e + 1) % count_)];
        if (t == 0) return Vec3f(a);
        if (t == 1) return Vec3f(b);
        const bool forward = std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
        const Vec3& p = forward ? a : b;
        const Vec3& q = forward ? b : a;
        const double s = forward ? t : 1 - t;
        return Vec3f(p + (q - p) * s);
    }
    Vec3f Position(const GridPoint& p) const {
        const unsigned edges = Edges(p);
        for (int e = 0; e < count_; ++e)
            if (edges & (1u << e)) return EdgePosition(e, EdgeParameter(e, p));
        return Vec3f(shape_.At(double(p.i) / double(n_), double(p.j) / double(n_)));
    }

  private:
    const Polygon& shape_;
    int count_;
    std::int64_t n_;
};

// An edge of the input, by its end points in canonical order.
struct EdgeKey {
    Vec3 a, b;
    bool operator<(const EdgeKey& o) const {
        return std::tie(a.x, a.y, a.z, b.x, b.y, b.z) <
               std::tie(o.a.x, o.a.y, o.a.z, o.b.x, o.b.y, o.b.z);
    }
};

EdgeKey CanonicalEdge(const Polygon& shape, int e, bool* forward) {
    const Vec3& a = shape.v[std::size_t(e)];
    const Vec3& b = shape.v[std::size_t((e + 1) % shape.count)];
    *forward = std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    return *forward ? EdgeKey{a, b} : EdgeKey{b, a};
}

// A cell: a leaf element, or one of its display sub-cells, by its corners on the grid.
struct Cell {
    GridPoint corner[4];
    NodeId leaf = 0;
};

// The cells of surface `s` and its grid level.
struct SurfaceCells {
    std::vector<Cell> cells;
    int level = 0;
    // Parameters (along each edge, ascending) of the vertices the mesh has on the surface's
    // edges: its own corners first, then those of the surfaces sharing the edge.
    std::vector<double> edge_points[4];
};

void SplitCell(const Cell& c, int count, int depth, std::vector<Cell>& out) {
    if (depth == 0) {
        out.push_back(c);
        return;
    }
    auto mid = [](const GridPoint& a, const GridPoint& b) {
        return GridPoint{(a.i + b.i) / 2, (a.j + b.j) / 2};
    };
    const GridPoint* p = c.corner;
    Cell k[4];
    for (Cell& x : k) x.leaf = c.leaf;
    if (count == 4) {
        const GridPoint m01 = mid(p[0], p[1]), m12 = mid(p[1], p[2]), m23 = mid(p[2], p[3]),
                        m30 = mid(p[3], p[0]), mc = mid(p[0], p[2]);
        const GridPoint q[4][4] = {
            {p[0], m01, mc, m30}, {m01, p[1], m12, mc}, {mc, m12, p[2], m23}, {m30, mc, m23, p[3]}};
        for (int a = 0; a < 4; ++a) std::copy(q[a], q[a] + 4, k[a].corner);
    } else {
        const GridPoint m01 = mid(p[0], p[1]), m12 = mid(p[1], p[2]), m20 = mid(p[2], p[0]);
        const GridPoint q[4][3] = {
            {p[0], m01, m20}, {m01, p[1], m12}, {m20, m12, p[2]}, {m12, m20, m01}};
        for (int a = 0; a < 4; ++a) std::copy(q[a], q[a] + 3, k[a].corner);
    }
    for (const Cell& x : k) SplitCell(x, count, depth - 1, out);
}

SurfaceCells CollectCells(const Hierarchy& h, std::uint32_t s, int extra_levels) {
    SurfaceCells sc;
    const int leaf_level = h.MaxLevel(s);
    if (leaf_level > kMaxGridLevel)
        throw Error("mesh export: surface " + std::to_string(s) + " is refined to level " +
                    std::to_string(leaf_level) + ", past the " + std::to_string(kMaxGridLevel) +
                    " levels a conforming mesh can index");
    const int extra = std::min(extra_levels, kMaxGridLevel - leaf_level);
    sc.level = leaf_level + extra;
    const double n = std::ldexp(1.0, sc.level);
    const int count = h.shape(s).count;
    std::vector<NodeId> stack{s};
    while (!stack.empty()) {
        const NodeId id = stack.back();
        stack.pop_back();
        if (!h.node(id).IsLeaf()) {
            const auto kids = h.Children(id);
            for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);
            continue;
        }
        double u[4], v[4];
        h.CornerParameters(id, u, v);
        Cell c;
        c.leaf = id;
        for (int k = 0; k < count; ++k)
            c.corner[k] = {std::int64_t(std::llround(u[k] * n)),
                           std::int64_t(std::llround(v[k] * n))};
        SplitCell(c, count, extra, sc.cells);
    }
    return sc;
}

// The corners of a surface's cells, sorted three ways for range queries along rows (j fixed),
// columns (i fixed) and anti-diagonals (i + j fixed).
class CornerIndex {
  public:
    CornerIndex(const std::vector<Cell>& cells, int count, std::int64_t n) : m_(n + 1) {
        for (const Cell& c : cells)
            for (int k = 0; k < count; ++k) {
                const GridPoint& p = c.corner[k];
                rows_.push_back(std::uint64_t(p.j * m_ + p.i));
                cols_.push_back(std::uint64_t(p.i * m_ + p.j));
                diagonals_.push_back(std::uint64_t((p.i + p.j) * m_ + p.i));
            }
        for (auto* v : {&rows_, &cols_, &diagonals_}) {
            std::sort(v->begin(), v->end());
            v->erase(std::unique(v->begin(), v->end()), v->end());
        }
    }
    // The corners strictly between a and b (on one row, column or anti-diagonal), in order
    // from a to b.
    void Between(const GridPoint& a, const GridPoint& b, std::vector<GridPoint>& out) const {
        out.clear();
        const std::vector<std::uint64_t>* keys;
        std::int64_t line, lo, hi;
        int kind;
        if (a.j == b.j) {
            keys = &rows_, line = a.j, lo = std::min(a.i, b.i), hi = std::max(a.i, b.i), kind = 0;
        } else if (a.i == b.i) {
            keys = &cols_, line = a.i, lo = std::min(a.j, b.j), hi = std::max(a.j, b.j), kind = 1;
        } else {
            keys = &diagonals_, line = a.i + a.j, lo = std::min(a.i, b.i), hi = std::max(a.i, b.i),
            kind = 2;
        }
        auto it = std::upper_bound(keys->begin(), keys->end(), std::uint64_t(line * m_ + lo));
        const auto end = std::lower_bound(it, keys->end(), std::uint64_t(line * m_ + hi));
        for (; it != end; ++it) {
            const std::int64_t x = std::int64_t(*it % std::uint64_t(m_));
            if (kind == 0) out.push_back({x, line});
            if (kind == 1) out.push_back({line, x});
            if (kind == 2) out.push_back({x, line - x});
        }
        const bool ascending = kind == 1 ? a.j < b.j : a.i < b.i;
        if (!ascending) std::reverse(out.begin(), out.end());
    }

  private:
    std::int64_t m_;
    std::vector<std::uint64_t> rows_, cols_, diagonals_;
};

// The triangles of one surface, with vertex indices local to it.
struct SurfaceMesh {
    std::vector<Vec3f> positions;
    std::vector<Rgb> radiance;
    std::vector<SurfaceParameter> parameters;
    std::vector<std::uint32_t> indices;
};

SurfaceMesh MeshSurface(const RadiositySystem& system, const SolutionField& field, std::uint32_t s,
                        const SurfaceCells& sc) {
    const Hierarchy& h = system.hierarchy();
    const Polygon& shape = system.scene().surfaces[s].shape;
    const SurfaceGrid grid(shape, sc.level);
    const int count = grid.count();
    const CornerIndex corners(sc.cells, count, grid.n());
    const DirectionalRadiance* directional =
        system.directional() && system.directional()->IsDirectional(s) ? system.directional()
                                                                       : nullptr;
    SurfaceMesh m;
    std::vector<Vec2> params;
    std::vector<Rgb> directional_sum;
    std::vector<std::uint32_t> directional_count;
    std::unordered_map<std::uint64_t, std::uint32_t> grid_vertices;
    std::map<std::pair<int, double>, std::uint32_t> edge_vertices;
    auto add = [&](const Vec3f& position, const Vec2& uv) {
        m.positions.push_back(position);
        params.push_back(uv);
        return std::uint32_t(m.positions.size() - 1);
    };
    auto grid_vertex = [&](const GridPoint& p) {
        const auto [it, fresh] = grid_vertices.try_emplace(grid.Key(p), 0);
        if (fresh)
            it->second = add(grid.Position(p),
                             {double(p.i) / double(grid.n()), double(p.j) / double(grid.n())});
        return it->second;
    };
    auto edge_vertex = [&](int e, double t) {
        const double scaled = t * double(grid.n());
        if (scaled == std::floor(scaled)) {
            const Vec2 uv = grid.EdgePoint(e, t);
            return grid_vertex(
                {std::llround(uv.x * double(grid.n())), std::llround(uv.y * double(grid.n()))});
        }
        const auto [it, fresh] = edge_vertices.try_emplace({e, t}, 0);
        if (fresh) it->second = add(grid.EdgePosition(e, t), grid.EdgePoint(e, t));
        return it->second;
    };

    std::vector<std::uint32_t> ring;
    std::vector<int> corner_at;  // ring position of each cell corner
    std::vector<GridPoint> between;
    for (const Cell& cell : sc.cells) {
        ring.clear();
        corner_at.assign(std::size_t(count), 0);
        for (int k = 0; k < count; ++k) {
            const GridPoint& a = cell.corner[k];
            const GridPoint& b = cell.corner[(k + 1) % count];
            corner_at[std::size_t(k)] = int(ring.size());
            ring.push_back(grid_vertex(a));
            const unsigned shared = grid.Edges(a) & grid.Edges(b);
            if (shared) {
                // On the surface's edge: every mesh vertex on it, this surface's or a neighbour's.
                int e = 0;
                while (!(shared & (1u << e))) ++e;
                const double ta = grid.EdgeParameter(e, a), tb = grid.EdgeParameter(e, b);
                const std::vector<double>& pts = sc.edge_points[e];
                auto lo = std::upper_bound(pts.begin(), pts.end(), std::min(ta, tb));
                auto hi = std::lower_bound(lo, pts.end(), std::max(ta, tb));
                if (ta < tb) {
                    for (auto it = lo; it != hi; ++it) ring.push_back(edge_vertex(e, *it));
                } else {
                    for (auto it = hi; it != lo;) ring.push_back(edge_vertex(e, *--it));
                }
            } else {
                corners.Between(a, b, between);
                for (const GridPoint& p : between) ring.push_back(grid_vertex(p));
            }
        }
        if (directional) {
            const Rgb d = MeanDirectionalRadiance(system, *directional, cell.leaf,
                                                  Vec3(h.shape(cell.leaf).normal));
            directional_sum.resize(m.positions.size());
            directional_count.resize(m.positions.size(), 0);
            for (std::uint32_t v : ring) directional_sum[v] += d, ++directional_count[v];
        }
        const int n = int(ring.size());
        auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            m.indices.insert(m.indices.end(), {a, b, c});
        };
        // Fan from a corner whose two edges have no extra vertex (no degenerate triangles), or
        // else from a vertex added at the cell's centre.
        int apex = -1;
        for (int k = 0; k < count && apex < 0; ++k) {
            const int next = k + 1 < count ? corner_at[std::size_t(k + 1)] : n;
            const int prev_start = corner_at[std::size_t((k + count - 1) % count)];
            const int prev_len = k > 0 ? corner_at[std::size_t(k)] - prev_start : n - prev_start;
            if (next - corner_at[std::size_t(k)] == 1 && prev_len == 1)
                apex = corner_at[std::size_t(k)];
        }
        if (apex >= 0) {
            for (int q = 1; q + 1 < n; ++q)
                emit(ring[std::size_t(apex)], ring[std::size_t((apex + q) % n)],
                     ring[std::size_t((apex + q + 1) % n)]);
            continue;
        }
        Vec2 centre{0, 0};
        for (int k = 0; k < count; ++k) {
            centre.x += double(cell.corner[k].i) / double(grid.n()) / count;
            centre.y += double(cell.corner[k].j) / double(grid.n()) / count;
        }
        const std::uint32_t c = add(Vec3f(shape.At(centre.x, centre.y)), centre);
        if (directional) {
            directional_sum.resize(m.positions.size());
            directional_count.resize(m.positions.size(), 0);
            directional_sum[c] = MeanDirectionalRadiance(system, *directional, cell.leaf,
                                                         Vec3(h.shape(cell.leaf).normal));
            directional_count[c] = 1;
        }
        for (int q = 0; q < n; ++q) emit(c, ring[std::size_t(q)], ring[std::size_t((q + 1) % n)]);
    }

    m.radiance.resize(m.positions.size());
    m.parameters.resize(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        m.parameters[v] = {float(params[v].x), float(params[v].y)};
        m.radiance[v] = field.RadiosityAt(s, params[v].x, params[v].y) * float(kInvPi);
        if (directional && v < directional_count.size() && directional_count[v] > 0)
            m.radiance[v] += directional_sum[v] / float(directional_count[v]);
    }
    return m;
}

}  // namespace

ConformingMesh BuildConformingMesh(const RadiositySystem& system, int extra_levels,
                                   Interrupter* interrupter) {
    const Hierarchy& h = system.hierarchy();
    const Scene& scene = system.scene();
    const std::size_t surfaces = h.surface_count();
    std::vector<SurfaceCells> cells(surfaces);
    ProgressTask progress(interrupter, "Mesh", 2 * surfaces);
    tbb::parallel_for(std::size_t(0), surfaces, [&](std::size_t s) {
        if (h.shape(NodeId(s)).count >= 3) {
            cells[s] = CollectCells(h, std::uint32_t(s), extra_levels);
            // This surface's own vertices on its edges.
            const SurfaceGrid grid(scene.surfaces[s].shape, cells[s].level);
            for (const Cell& c : cells[s].cells)
                for (int k = 0; k < grid.count(); ++k) {
                    const unsigned edges = grid.Edges(c.corner[k]);
                    for (int e = 0; e < grid.count(); ++e)
                        if (edges & (1u << e))
                            cells[s].edge_points[e].push_back(grid.EdgeParameter(e, c.corner[k]));
                }
        }
        progress.Advance();
    });

    // Surfaces sharing an edge take each other's vertices on it, in the edge's canonical
    // direction.
    std::map<EdgeKey, std::vector<std::pair<std::uint32_t, int>>> shared;
    for (std::size_t s = 0; s < surfaces; ++s) {
        const Polygon& shape = scene.surfaces[s].shape;
        if (shape.count < 3) continue;
        for (int e = 0; e < shape.count; ++e) {
            bool forward;
            shared[CanonicalEdge(shape, e, &forward)].emplace_back(std::uint32_t(s), e);
        }
    }
    for (const auto& [key, sides] : shared) {
        if (sides.size() < 2) continue;
        std::vector<double> canonical;
        for (const auto& [s, e] : sides) {
            bool forward;
            CanonicalEdge(scene.surfaces[s].shape, e, &forward);
            for (double t : cells[s].edge_points[e]) canonical.push_back(forward ? t : 1 - t);
        }
        for (const auto& [s, e] : sides) {
            bool forward;
            CanonicalEdge(scene.surfaces[s].shape, e, &forward);
            for (double c : canonical) cells[s].edge_points[e].push_back(forward ? c : 1 - c);
        }
    }
    for (SurfaceCells& sc : cells)
        for (std::vector<double>& pts : sc.edge_points) {
            std::sort(pts.begin(), pts.end());
            pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
        }

    const SolutionField field(system, extra_levels);
    std::vector<SurfaceMesh> meshes(surfaces);
    tbb::parallel_for(std::size_t(0), surfaces, [&](std::size_t s) {
        if (!cells[s].cells.empty())
            meshes[s] = MeshSurface(system, field, std::uint32_t(s), cells[s]);
        progress.Advance();
    });

    ConformingMesh out;
    std::size_t vertices = 0, indices = 0;
    for (const SurfaceMesh& m : meshes) vertices += m.positions.size(), indices += m.indices.size();
    out.positions.reserve(vertices);
    out.radiance.reserve(vertices);
    out.parameters.reserve(vertices);
    out.indices.reserve(indices);
    for (std::size_t s = 0; s < surfaces; ++s) {
        SurfaceMesh& m = meshes[s];
        out.cells += cells[s].cells.size();
        if (m.indices.empty()) continue;
        ConformingMesh::Part part;
        part.surface = std::uint32_t(s);
        part.first_vertex = out.positions.size();
        part.vertex_count = std::uint32_t(m.positions.size());
        part.first_index = out.indices.size();
        part.index_count = m.indices.size();
        out.positions.insert(out.positions.end(), m.positions.begin(), m.positions.end());
        out.radiance.insert(out.radiance.end(), m.radiance.begin(), m.radiance.end());
        out.parameters.insert(out.parameters.end(), m.parameters.begin(), m.parameters.end());
        out.indices.insert(out.indices.end(), m.indices.begin(), m.indices.end());
        out.parts.push_back(part);
        m = SurfaceMesh();
    }
    return out;
}

}  // namespace wavelux
