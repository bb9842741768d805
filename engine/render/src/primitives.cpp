#include "softbench/render/primitives.h"

#include <cmath>
#include <numbers>

#include "softbench/common/check.h"

namespace sb::render {
namespace {
void CheckSize(const char* field, double v) {
  if (!(v > 0) || !std::isfinite(v)) InvalidArgument(field, v, "must be finite and > 0 [m]");
}
void CheckCount(const char* field, int v, int min) {
  if (v < min) InvalidArgument(field, v, "must be >= " + std::to_string(min));
}
}  // namespace

TriangleMesh MakeBox(const Vec3& size) {
  CheckSize("box.size.x", size.x());
  CheckSize("box.size.y", size.y());
  CheckSize("box.size.z", size.z());
  TriangleMesh m;
  m.V.resize(3, 8);
  for (int i = 0; i < 8; ++i)
    m.V.col(i) = 0.5 * Vec3((i & 1) ? size.x() : -size.x(), (i & 2) ? size.y() : -size.y(), (i & 4) ? size.z() : -size.z());
  // Two CCW-outward triangles per face; vertex index bits: x = 1, y = 2, z = 4.
  m.F.resize(3, 12);
  m.F << 0, 0, 4, 4, 0, 0, 1, 1, 0, 0, 2, 2,  //
      2, 3, 5, 7, 1, 5, 3, 7, 4, 6, 6, 7,       //
      3, 1, 7, 6, 5, 4, 7, 5, 6, 2, 7, 3;
  return m;
}

TriangleMesh MakeCylinder(double radius, double length, int segments) {
  CheckSize("cylinder.radius", radius);
  CheckSize("cylinder.length", length);
  CheckCount("cylinder.segments", segments, 3);
  const int n = segments;
  TriangleMesh m;
  m.V.resize(3, 2 * n + 2);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    m.V.col(i) = Vec3(radius * std::cos(a), radius * std::sin(a), -0.5 * length);
    m.V.col(n + i) = Vec3(radius * std::cos(a), radius * std::sin(a), 0.5 * length);
  }
  m.V.col(2 * n) = Vec3(0, 0, -0.5 * length);
  m.V.col(2 * n + 1) = Vec3(0, 0, 0.5 * length);
  m.F.resize(3, 4 * n);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.F.col(4 * i) << i, j, n + j;           // side
    m.F.col(4 * i + 1) << i, n + j, n + i;   // side
    m.F.col(4 * i + 2) << 2 * n, j, i;       // bottom cap (normal −z)
    m.F.col(4 * i + 3) << 2 * n + 1, n + i, n + j;  // top cap (normal +z)
  }
  return m;
}

TriangleMesh MakePlane(double size_x, double size_y, int nx, int ny) {
  CheckSize("plane.size_x", size_x);
  CheckSize("plane.size_y", size_y);
  CheckCount("plane.nx", nx, 1);
  CheckCount("plane.ny", ny, 1);
  TriangleMesh m;
  m.V.resize(3, (nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.V.col(j * (nx + 1) + i) = Vec3(size_x * (double(i) / nx - 0.5), size_y * (double(j) / ny - 0.5), 0);
  m.F.resize(3, 2 * nx * ny);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      m.F.col(f++) << a, b, d;
      m.F.col(f++) << a, d, c;
    }
  return m;
}

TriangleMesh MakeSphere(double radius, int rings, int segments) {
  CheckSize("sphere.radius", radius);
  CheckCount("sphere.rings", rings, 2);
  CheckCount("sphere.segments", segments, 3);
  // Vertices: south pole, (rings − 1) latitude circles, north pole.
  const int nc = rings - 1;
  TriangleMesh m;
  m.V.resize(3, 2 + nc * segments);
  m.V.col(0) = Vec3(0, 0, -radius);
  for (int r = 0; r < nc; ++r) {
    const double th = std::numbers::pi * (r + 1) / rings;  // from the south pole
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * std::numbers::pi * s / segments;
      m.V.col(1 + r * segments + s) =
          radius * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th));
    }
  }
  const int north = 1 + nc * segments;
  m.V.col(north) = Vec3(0, 0, radius);
  m.F.resize(3, 2 * segments * (rings - 1));
  int f = 0;
  for (int s = 0; s < segments; ++s) {
    const int t = (s + 1) % segments;
    m.F.col(f++) << 0, 1 + t, 1 + s;
    for (int r = 0; r + 1 < nc; ++r) {
      const int a = 1 + r * segments + s, b = 1 + r * segments + t, c = a + segments, d = b + segments;
      m.F.col(f++) << a, b, d;
      m.F.col(f++) << a, d, c;
    }
    m.F.col(f++) << north, 1 + (nc - 1) * segments + s, 1 + (nc - 1) * segments + t;
  }
  SB_CHECK(f == m.F.cols());
  return m;
}

}  // namespace sb::render
