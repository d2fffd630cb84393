#include "core/shapes.h"

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <tuple>

#include "core/error.h"

namespace fabkit::shapes {

Mesh icosphere(int subdivisions, double radius) {
  FABKIT_ASSERT(subdivisions >= 0 && subdivisions <= 9, "icosphere subdivisions out of range");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh m;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  m.faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& p : m.positions) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      const int idx = m.num_vertices();
      m.positions.push_back((m.positions[a] + m.positions[b]).normalized());
      midpoint.emplace(key, idx);
      return idx;
    };
    std::vector<Tri> faces;
    faces.reserve(4 * m.faces.size());
    for (const Tri& f : m.faces) {
      const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      faces.push_back({f[0], a, c});
      faces.push_back({f[1], b, a});
      faces.push_back({f[2], c, b});
      faces.push_back({a, b, c});
    }
    m.faces = std::move(faces);
  }
  for (Vec3& p : m.positions) p *= radius;
  return m;
}

Mesh torus(double major_radius, double minor_radius, int nu, int nv) {
  FABKIT_ASSERT(nu >= 3 && nv >= 3, "torus needs nu, nv >= 3");
  Mesh m;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < nu; ++i) {
    const double u = two_pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = two_pi * j / nv;
      const double rr = major_radius + minor_radius * std::cos(v);
      m.positions.emplace_back(rr * std::cos(u), rr * std::sin(u), minor_radius * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

Mesh cylinder(double radius, double height, int n_around, int n_along, bool capped) {
  FABKIT_ASSERT(n_around >= 3 && n_along >= 1, "cylinder needs n_around >= 3, n_along >= 1");
  Mesh m;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int j = 0; j <= n_along; ++j) {
    const double z = height * j / n_along;
    for (int i = 0; i < n_around; ++i) {
      const double a = two_pi * i / n_around;
      m.positions.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  }
  auto id = [&](int i, int j) { return j * n_around + (i % n_around); };
  for (int j = 0; j < n_along; ++j) {
    for (int i = 0; i < n_around; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  if (capped) {
    const int bottom = m.num_vertices();
    m.positions.emplace_back(0, 0, 0);
    const int top = m.num_vertices();
    m.positions.emplace_back(0, 0, height);
    for (int i = 0; i < n_around; ++i) {
      m.faces.push_back({bottom, id(i + 1, 0), id(i, 0)});
      m.faces.push_back({top, id(i, n_along), id(i + 1, n_along)});
    }
  }
  return m;
}

namespace {

// Builds the boundary surface of a set of unit voxels, each voxel face split in n x n quads.
// Vertices are welded on an integer lattice of spacing 1/n.
Mesh voxel_surface(const std::set<std::tuple<int, int, int>>& voxels, int n) {
  Mesh m;
  std::map<std::tuple<int, int, int>, int> lattice;
  auto vertex = [&](int x, int y, int z) {
    auto key = std::make_tuple(x, y, z);
    auto it = lattice.find(key);
    if (it != lattice.end()) return it->second;
    const int idx = m.num_vertices();
    m.positions.emplace_back(double(x) / n, double(y) / n, double(z) / n);
    lattice.emplace(key, idx);
    return idx;
  };
  const int dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& [x, y, z] : voxels) {
    for (const auto& d : dirs) {
      if (voxels.count({x + d[0], y + d[1], z + d[2]})) continue;
      // Axis of the normal, and the two in-plane axes ordered so (u, v, normal) is right-handed.
      const int axis = d[0] ? 0 : (d[1] ? 1 : 2);
      const int sign = d[axis];
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (sign < 0) std::swap(u, v);
      int base[3] = {x * n, y * n, z * n};
      if (sign > 0) base[axis] += n;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          int c[4][3];
          const int offs[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int q = 0; q < 4; ++q) {
            for (int a = 0; a < 3; ++a) c[q][a] = base[a];
            c[q][u] += offs[q][0];
            c[q][v] += offs[q][1];
          }
          int ids[4];
          for (int q = 0; q < 4; ++q) ids[q] = vertex(c[q][0], c[q][1], c[q][2]);
          m.faces.push_back({ids[0], ids[1], ids[2]});
          m.faces.push_back({ids[0], ids[2], ids[3]});
        }
      }
    }
  }
  return m;
}

}  // namespace

Mesh cube(double size, int n) {
  FABKIT_ASSERT(n >= 1, "cube needs n >= 1");
  Mesh m = voxel_surface({{0, 0, 0}}, n);
  for (Vec3& p : m.positions) p *= size;
  return m;
}

Mesh genus_slab(int genus, int n) {
  FABKIT_ASSERT(genus >= 0 && n >= 1, "genus_slab needs genus >= 0, n >= 1");
  // A 3 x (2g+1) ring-of-rings slab, one voxel thick; holes at (1, 2k+1).
  std::set<std::tuple<int, int, int>> voxels;
  const int len = 2 * genus + 1;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < len; ++y)
      if (!(x == 1 && y % 2 == 1)) voxels.insert({x, y, 0});
  return voxel_surface(voxels, n);
}

}  // namespace fabkit::shapes
