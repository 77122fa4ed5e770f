#pragma once
// Ear-clipping triangulation of polygons with any number of vertices.

#include <array>
#include <cstddef>
#include <vector>

#include "geometry/vec.h"

namespace wavelux {

// Splits the polygon `p` (vertices in order, at least 3) into triangles given as index triples
// in the polygon's winding. Corners are tested in the polygon's projection onto the coordinate
// plane most nearly perpendicular to its Newell normal (the normal of its vector area), so
// a slightly non-planar polygon triangulates as that projection does.
//
// The polygon may contain seams: edges traversed in both directions that join a hole to the
// outline, so that positions repeat. A vertex at the same (projected) position as a corner of
// a candidate ear does not block it, which is what makes bridged holes triangulate correctly.
//
// Corners whose edges are collinear (twice the projected area within 1e-12 of the squared
// projected size) give no triangle. When no ear is left (a self-intersecting polygon) a
// collinear corner is dropped, or else the most convex corner is clipped, so the loop always
// ends. The result is empty for a polygon without projected area.
std::vector<std::array<std::size_t, 3>> Triangulate(const std::vector<Vec3>& p);

}  // namespace wavelux
