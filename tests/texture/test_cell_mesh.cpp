// Cell inflation and periodic meshing (texture/cell_mesh.h).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "texture/cell_mesh.h"
#include "texture/elasticity.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {
namespace {

Pattern pattern(std::vector<BaseEdge> edges, double thickness = 0.5) {
  return Pattern::from_topology(std::move(edges), ThicknessOn::kNodes, thickness);
}

TEST(CellMeshExplore, Print) {
  const std::vector<std::pair<const char*, Pattern>> patterns = {
      {"cross", pattern({{0, 1}}, 1.0)},
      {"bcc", pattern({{0, 3}}, 1.0)},
      {"T0", pattern({{1, 14}, {3, 14}}, 0.8)},
  };
  for (const auto& [name, p] : patterns) {
    const WireNetwork w = expand_pattern(p);
    for (int res : {16, 24, 32, 48, 64}) {
      CellMeshOptions o;
      o.resolution = res;
      auto t0 = std::chrono::steady_clock::now();
      const CellMesh c = mesh_cell(w, o);
      auto t1 = std::chrono::steady_clock::now();
      const SurfaceCheck sc = check_surface(c.surface);
      TetHomogenizationOptions ho;
      ho.cell_max = Vec3::Constant(c.cell_size_mm);
      const auto r = homogenize_cubic_cell(c.tets, ho);
      if (res == 16) { const auto r2 = homogenize_tets(c.tets, ho); std::printf("full: C11 %.6f C12 %.6f C44 %.6f  diff %.2e\n", r2.stiffness(0,0), r2.stiffness(0,1), r2.stiffness(3,3), (r2.stiffness - r.stiffness).norm() / r2.stiffness.norm()); }
      auto t2 = std::chrono::steady_clock::now();
      std::printf("%s res %d: tets %zu vf %.5f surfvol %.5f closed %d manifold %d (be %d nme %d nmv %d) dih %.1f..%.1f snapped %d dropped %d voids %d comps %d  mesh %.3fs hom %.3fs (%s) C11 %.4f C12 %.4f C44 %.4f asym %.2e\n",
                  name, c.resolution, c.tets.tets.size(), c.volume_fraction, sc.volume / c.volume_mm3, sc.closed, sc.manifold,
                  sc.boundary_edges, sc.non_manifold_edges, sc.non_manifold_vertices, c.min_dihedral_deg, c.max_dihedral_deg,
                  c.snapped_vertices, c.dropped_tets, c.enclosed_voids, material_components(c),
                  std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
                  std::to_string(r.dofs).c_str(), r.stiffness(0, 0), r.stiffness(0, 1), r.stiffness(3, 3),
                  std::max({std::abs(r.stiffness(0, 0) - r.stiffness(2, 2)), std::abs(r.stiffness(3, 3) - r.stiffness(5, 5)), std::abs(r.stiffness(0,3))}) / r.stiffness(0, 0));
      std::fflush(stdout);
    }
  }
}

}  // namespace
}  // namespace fabkit::texture
