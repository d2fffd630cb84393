#include "texture/tiling.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "core/point_index.h"
#include "texture/face_key.h"

namespace fabkit::texture {

Mesh tile_surface(const CellMesh& cell, int nx, int ny, int nz) {
  const double s = cell.cell_size_mm;
  PointIndex index(1e-9 * s);
  std::vector<Tri> faces;
  faces.reserve(cell.surface.faces.size() * nx * ny * nz);
  std::vector<int> map(cell.surface.positions.size());
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 shift(i * s, j * s, k * s);
        for (size_t v = 0; v < map.size(); ++v) map[v] = index.insert(cell.surface.positions[v] + shift);
        for (const Tri& f : cell.surface.faces) faces.push_back({map[f[0]], map[f[1]], map[f[2]]});
      }
  // Faces shared by two cells appear twice (once per side): drop both.
  std::unordered_map<FaceKey, int, FaceKeyHash> count;
  const auto key = [](const Tri& f) { return FaceKey::of(f); };
  for (const Tri& f : faces) ++count[key(f)];
  Mesh out;
  std::vector<int> used(index.size(), -1);
  for (const Tri& f : faces) {
    if (count[key(f)] != 1) continue;
    Tri g = f;
    for (int& v : g) {
      if (used[v] < 0) {
        used[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(index.points()[v]);
      }
      v = used[v];
    }
    out.faces.push_back(g);
  }
  return out;
}

}  // namespace fabkit::texture
