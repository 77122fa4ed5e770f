#include "geometry/triangulate.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wavelux {

std::vector<std::array<std::size_t, 3>> Triangulate(const std::vector<Vec3>& p) {
    Vec3 normal{};
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) normal += Cross(p[i], p[(i + 1) % n]);
    // Project onto the plane of the dominant normal axis, keeping counter-clockwise order.
    int ax = 0;
    if (std::abs(normal.y) > std::abs(normal[ax])) ax = 1;
    if (std::abs(normal.z) > std::abs(normal[ax])) ax = 2;
    const int ix = (ax + 1) % 3, iy = (ax + 2) % 3;
    const double sign = normal[ax] >= 0 ? 1 : -1;
    std::vector<Vec2> q(n);
    for (std::size_t i = 0; i < n; ++i) q[i] = {p[i][ix], sign * p[i][iy]};
    auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
        return (q[b].x - q[a].x) * (q[c].y - q[a].y) - (q[b].y - q[a].y) * (q[c].x - q[a].x);
    };
    auto same = [&](std::size_t a, std::size_t b) { return q[a].x == q[b].x && q[a].y == q[b].y; };
    double scale = 0;
    for (std::size_t i = 0; i < n; ++i)
        scale = std::max({scale, std::abs(q[i].x - q[0].x), std::abs(q[i].y - q[0].y)});
    const double eps = 1e-12 * scale * scale;
    std::vector<std::size_t> idx(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    std::vector<std::array<std::size_t, 3>> tris;
    while (idx.size() > 3) {
        const std::size_t m = idx.size();
        std::size_t best = m;
        for (std::size_t i = 0; i < m && best == m; ++i) {
            const std::size_t a = idx[(i + m - 1) % m], b = idx[i], c = idx[(i + 1) % m];
            if (cross(a, b, c) <= eps) continue;
            bool ear = true;
            for (std::size_t k : idx) {
                if (k == a || k == b || k == c || same(k, a) || same(k, b) || same(k, c)) continue;
                if (cross(a, b, k) >= 0 && cross(b, c, k) >= 0 && cross(c, a, k) >= 0) {
                    ear = false;
                    break;
                }
            }
            if (ear) best = i;
        }
        if (best == m) {
            // No ear: drop a degenerate (collinear) corner if there is one, else clip the
            // most convex corner so the loop always terminates.
            double top = -std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < m; ++i) {
                const double c = cross(idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
                if (std::abs(c) <= eps) {
                    best = i;
                    break;
                }
                if (c > top) top = c, best = i;
            }
            if (best == m) best = 0;  // only with non-finite coordinates
            const std::size_t a = idx[(best + m - 1) % m], b = idx[best], c = idx[(best + 1) % m];
            if (std::abs(cross(a, b, c)) > eps) tris.push_back({a, b, c});
        } else {
            tris.push_back({idx[(best + m - 1) % m], idx[best], idx[(best + 1) % m]});
        }
        idx.erase(idx.begin() + long(best));
    }
    if (std::abs(cross(idx[0], idx[1], idx[2])) > eps) tris.push_back({idx[0], idx[1], idx[2]});
    return tris;
}

}  // namespace wavelux
