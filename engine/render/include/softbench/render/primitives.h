#pragma once
/// Closed/analytic meshes for grippers, tables and tests. All in their own frame M, centred at
/// the origin, faces CCW seen from outside (the renderer is two-sided anyway). Sizes in [m].
#include "softbench/common/geometry.h"

namespace sb::render {

/// Box with full edge lengths `size` (x, y, z): 8 vertices, 12 triangles.
TriangleMesh MakeBox(const Vec3& size);
/// Closed cylinder, axis z, from z = −length/2 to +length/2, `segments` ≥ 3 sides (a prism
/// inscribed in the circle: the true surface is between r·cos(π/segments) and r).
TriangleMesh MakeCylinder(double radius, double length, int segments = 24);
/// Rectangle in the z = 0 plane, size_x × size_y, normal +z, split into nx × ny quads.
TriangleMesh MakePlane(double size_x, double size_y, int nx = 1, int ny = 1);
/// UV sphere, `rings` ≥ 2 latitude bands, `segments` ≥ 3 longitude bands (vertices on the sphere).
TriangleMesh MakeSphere(double radius, int rings = 16, int segments = 32);

/// Throws std::invalid_argument if a size is not finite and > 0 or a count is too small
/// (these functions call it).

}  // namespace sb::render
