#pragma once
// Tessellation of MGF's primitives into planar polygons, in the primitive's own (untransformed)
// coordinates. `segments` (at least 3) divides every circle; a sphere has max(2, segments / 2)
// latitude bands (triangles at the poles, quads between), a torus tube max(3, segments / 2)
// segments. Polygons are counter-clockwise seen from outside, or from inside where MGF's
// negative radii turn a surface inward. Bad parameters throw SceneError at `at`.

#include <vector>

#include "geometry/vec.h"
#include "scene/mgf_entities.h"
#include "util/error.h"

namespace wavelux::mgf {

// The polygons of a tessellation and, for curved primitives (sph, cyl, cone, torus), the exact
// unit normal of the surface at each of their vertices (the same layout, on the side the
// polygons face); `normals` is empty for flat ones.
struct Polygons {
    std::vector<std::vector<Vec3>> polygons, normals;
};

// sph: a sphere about `c` of radius |r| > 0, its poles on the z axis; r < 0 faces inward.
Polygons TessellateSphere(const Vec3& c, double r, int segments, const SourceLocation& at);
// cone (cyl when r1 = r2): the lateral surface from p1 (radius r1) to p2 (radius r2), without
// caps; the radii share a sign, at most one is 0, and negative ones face inward.
Polygons TessellateCone(const Vec3& p1, double r1, const Vec3& p2, double r2, int segments,
                        const SourceLocation& at);
// ring: the annulus between radii 0 ≤ rmin < rmax about c.p (a disc when rmin = 0), facing
// c.n.
Polygons TessellateRing(const Vertex& c, double rmin, double rmax, int segments,
                        const SourceLocation& at);
// torus: tube radius (|rmax| − |rmin|) / 2 at distance (|rmax| + |rmin|) / 2 from c.p, about
// the axis c.n; negative radii face inward.
Polygons TessellateTorus(const Vertex& c, double rmin, double rmax, int segments,
                         const SourceLocation& at);
// prism: `base` extruded by `length` against the base's normal (along it when negative), with
// the base and the far cap.
Polygons TessellatePrism(const std::vector<Vec3>& base, double length, const SourceLocation& at);

}  // namespace wavelux::mgf
