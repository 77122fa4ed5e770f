#include "scene/mgf_primitives.h"
#include "util/math.h"

#include <algorithm>
#include <cmath>

namespace wavelux::mgf {
namespace {

// Orients a polygon so its normal points away from (outward) or toward a reference point;
// its vertex normals `normals` (outward ones, or none) follow its vertices and turn with it.
void Orient(std::vector<Vec3>& poly, const Vec3& ref, bool outward,
            std::vector<Vec3>* normals = nullptr) {
    Vec3 area{}, c{};
    for (std::size_t i = 0; i < poly.size(); ++i) {
        area += Cross(poly[i], poly[(i + 1) % poly.size()]);
        c += poly[i];
    }
    c = c / double(poly.size());
    if ((Dot(area, c - ref) > 0) != outward) {
        std::reverse(poly.begin(), poly.end());
        if (normals) std::reverse(normals->begin(), normals->end());
    }
    if (normals && !outward)
        for (Vec3& n : *normals) n = -n;
}

// u and w: unit vectors perpendicular to the unit `axis` with u × w = axis.
void Frame(const Vec3& axis, Vec3& u, Vec3& w) {
    Vec3 t, b;
    OrthonormalBasis(axis, t, b);
    u = t;
    w = Cross(axis, u);
}

}  // namespace

Polygons TessellateSphere(const Vec3& c, double r, int segments, const SourceLocation& at) {
    if (r == 0) throw SceneError(at, "sphere radius must be non-zero");
    const double rad = std::abs(r);
    const int nlon = segments, nlat = std::max(2, segments / 2);
    // The outward unit normal at latitude j, longitude i; the vertex is c + rad · normal.
    auto normal = [&](int i, int j) {
        if (j == 0) return Vec3{0, 0, 1};
        if (j == nlat) return Vec3{0, 0, -1};
        const double th = kPi * j / nlat, ph = 2 * kPi * (i % nlon) / nlon;
        return Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
    };
    Polygons polys;
    for (int j = 0; j < nlat; ++j) {
        for (int i = 0; i < nlon; ++i) {
            std::vector<Vec3> n;
            if (j == 0)
                n = {normal(i, 0), normal(i, 1), normal(i + 1, 1)};
            else if (j == nlat - 1)
                n = {normal(i, j), normal(i, nlat), normal(i + 1, j)};
            else
                n = {normal(i, j), normal(i, j + 1), normal(i + 1, j + 1), normal(i + 1, j)};
            std::vector<Vec3> f;
            for (const Vec3& d : n) f.push_back(c + d * rad);
            Orient(f, c, r > 0, &n);
            polys.polygons.push_back(std::move(f));
            polys.normals.push_back(std::move(n));
        }
    }
    return polys;
}

Polygons TessellateCone(const Vec3& p1, double r1, const Vec3& p2, double r2, int segments,
                        const SourceLocation& at) {
    if (r1 * r2 < 0) throw SceneError(at, "cone radii must have the same sign");
    if (r1 == 0 && r2 == 0) throw SceneError(at, "radius must be non-zero");
    const Vec3 axis = p2 - p1;
    if (!(Length(axis) > 0)) throw SceneError(at, "cylinder/cone end points coincide");
    const bool outward = r1 > 0 || r2 > 0;
    const double a1 = std::abs(r1), a2 = std::abs(r2);
    Vec3 u, w;
    Frame(Normalize(axis), u, w);
    const int n = segments;
    const Vec3 dir = Normalize(axis);
    const double length = Length(axis);
    auto radial = [&](double i) {
        const double ph = 2 * kPi * i / n;
        return u * std::cos(ph) + w * std::sin(ph);
    };
    auto ring = [&](const Vec3& c, double r, int i) { return c + radial(i % n) * r; };
    // The outward normal of the lateral surface along the radial direction at angle index i:
    // perpendicular to the slant line, tilted back along the axis as the radius grows. At an
    // apex (radius 0) it is taken at the face's middle angle.
    auto normal = [&](double i) { return Normalize(radial(i) * length - dir * (a2 - a1)); };
    Polygons polys;
    for (int i = 0; i < n; ++i) {
        std::vector<Vec3> f, nf;
        if (a1 == 0) {
            f = {p1, ring(p2, a2, i), ring(p2, a2, i + 1)};
            nf = {normal(i + 0.5), normal(i), normal(i + 1)};
        } else if (a2 == 0) {
            f = {ring(p1, a1, i), p2, ring(p1, a1, i + 1)};
            nf = {normal(i), normal(i + 0.5), normal(i + 1)};
        } else {
            f = {ring(p1, a1, i), ring(p2, a2, i), ring(p2, a2, i + 1), ring(p1, a1, i + 1)};
            nf = {normal(i), normal(i), normal(i + 1), normal(i + 1)};
        }
        // Reference: the axis point at the face's mean height.
        Vec3 m{};
        for (const Vec3& v : f) m += v;
        m = m / double(f.size());
        Orient(f, p1 + dir * Dot(m - p1, dir), outward, &nf);
        polys.polygons.push_back(std::move(f));
        polys.normals.push_back(std::move(nf));
    }
    return polys;
}

Polygons TessellateRing(const Vertex& c, double rmin, double rmax, int segments,
                        const SourceLocation& at) {
    if (!c.has_normal) throw SceneError(at, "ring centre vertex needs a normal");
    if (rmin < 0 || !(rmax > rmin)) throw SceneError(at, "ring needs 0 ≤ rmin < rmax");
    const Vec3 nrm = Normalize(c.n);
    Vec3 u, w;
    Frame(nrm, u, w);
    const int n = segments;
    auto pt = [&](double r, int i) {
        const double ph = 2 * kPi * (i % n) / n;
        return c.p + (u * std::cos(ph) + w * std::sin(ph)) * r;
    };
    Polygons polys;
    for (int i = 0; i < n; ++i) {
        if (rmin == 0)
            polys.polygons.push_back({c.p, pt(rmax, i), pt(rmax, i + 1)});
        else
            polys.polygons.push_back({pt(rmin, i), pt(rmax, i), pt(rmax, i + 1), pt(rmin, i + 1)});
    }
    return polys;  // counter-clockwise about the normal by construction
}

Polygons TessellateTorus(const Vertex& c, double rmin, double rmax, int segments,
                         const SourceLocation& at) {
    if (!c.has_normal) throw SceneError(at, "torus centre vertex needs a normal");
    if (rmin * rmax < 0 || (rmin != 0 && (rmin > 0) != (rmax > 0)) ||
        !(std::abs(rmax) > std::abs(rmin)))
        throw SceneError(at, "torus needs |rmin| < |rmax| with matching signs");
    const bool outward = rmax > 0;
    const double big = 0.5 * (std::abs(rmax) + std::abs(rmin));
    const double tube = 0.5 * (std::abs(rmax) - std::abs(rmin));
    const Vec3 nrm = Normalize(c.n);
    Vec3 u, w;
    Frame(nrm, u, w);
    const int n = segments, m = std::max(3, segments / 2);
    // The outward unit normal at tube angle j of the ring at angle i (the direction from the
    // tube's centre circle); the vertex is that circle's point plus tube · normal.
    auto normal = [&](int i, int j) {
        const double ph = 2 * kPi * (i % n) / n, th = 2 * kPi * (j % m) / m;
        const Vec3 radial = u * std::cos(ph) + w * std::sin(ph);
        return radial * std::cos(th) + nrm * std::sin(th);
    };
    auto pt = [&](int i, int j) {
        const double ph = 2 * kPi * (i % n) / n;
        return c.p + (u * std::cos(ph) + w * std::sin(ph)) * big + normal(i, j) * tube;
    };
    Polygons polys;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < m; ++j) {
            std::vector<Vec3> f = {pt(i, j), pt(i + 1, j), pt(i + 1, j + 1), pt(i, j + 1)};
            std::vector<Vec3> nf = {normal(i, j), normal(i + 1, j), normal(i + 1, j + 1),
                                    normal(i, j + 1)};
            const double ph = 2 * kPi * (i + 0.5) / n;
            const Vec3 centre = c.p + (u * std::cos(ph) + w * std::sin(ph)) * big;
            Orient(f, centre, outward, &nf);
            polys.polygons.push_back(std::move(f));
            polys.normals.push_back(std::move(nf));
        }
    }
    return polys;
}

Polygons TessellatePrism(const std::vector<Vec3>& base, double length, const SourceLocation& at) {
    Vec3 area{};
    for (std::size_t i = 0; i < base.size(); ++i)
        area += Cross(base[i], base[(i + 1) % base.size()]);
    if (!(Length(area) > 0)) throw SceneError(at, "prism base has zero area");
    if (length == 0) throw SceneError(at, "prism length must be non-zero");
    const Vec3 d = Normalize(area) * -length;  // extruded against the base normal
    Polygons polys;
    polys.polygons.push_back(base);
    std::vector<Vec3> top;
    for (auto it = base.rbegin(); it != base.rend(); ++it) top.push_back(*it + d);
    polys.polygons.push_back(top);
    for (std::size_t i = 0; i < base.size(); ++i) {
        const Vec3& a = base[i];
        const Vec3& b = base[(i + 1) % base.size()];
        polys.polygons.push_back({a, a + d, b + d, b});
    }
    return polys;
}

}  // namespace wavelux::mgf
