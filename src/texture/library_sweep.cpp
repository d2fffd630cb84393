#include "texture/library_sweep.h"

#include <chrono>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "texture/admissible.h"
#include "texture/fit.h"
#include "texture/pattern_gradient.h"

namespace fabkit::texture {

Json SweepGrid::to_json() const {
  return {{"offsets", offsets},
          {"thicknesses_mm", thicknesses_mm},
          {"variants", variants},
          {"attempts", attempts},
          {"resolution", resolution}};
}

Json SweepMaterial::to_json() const {
  return {{"E", youngs_modulus_mpa}, {"nu", poisson_ratio}, {"cell_size_mm", cell_size_mm}, {"d_min_mm", d_min_mm}};
}

Json SweepPoint::to_json() const {
  return {{"topology", topology}, {"parameters", parameters}, {"E", E},           {"nu", nu},
          {"G", G},               {"anisotropy", anisotropy}, {"volume_fraction", volume_fraction}};
}

SweepPoint SweepPoint::from_json(const Json& j) {
  SweepPoint p;
  p.topology = j.at("topology").get<int>();
  p.parameters = j.at("parameters").get<std::vector<double>>();
  p.E = j.at("E").get<double>();
  p.nu = j.at("nu").get<double>();
  p.G = j.at("G").get<double>();
  p.anisotropy = j.at("anisotropy").get<double>();
  p.volume_fraction = j.at("volume_fraction").get<double>();
  return p;
}

Json TopologySweep::to_json() const {
  Json pts = Json::array();
  for (const SweepPoint& p : points) pts.push_back(p.to_json());
  return {{"topology", topology}, {"grid_points", grid_points}, {"tried", tried},   {"inadmissible", inadmissible},
          {"failed", failed},     {"seconds", seconds},         {"points", pts}};
}

TopologySweep TopologySweep::from_json(const Json& j) {
  TopologySweep s;
  s.topology = j.at("topology").get<int>();
  s.grid_points = j.at("grid_points").get<double>();
  s.tried = j.at("tried").get<int>();
  s.inadmissible = j.at("inadmissible").get<int>();
  s.failed = j.at("failed").get<int>();
  s.seconds = j.at("seconds").get<double>();
  for (const Json& p : j.at("points")) s.points.push_back(SweepPoint::from_json(p));
  return s;
}

Pattern topology_pattern(const EnumeratedTopology& topology, const SweepMaterial& material) {
  Pattern p = Pattern::from_topology(topology.edges, ThicknessOn::kNodes, 0.5 * material.cell_size_mm / 5.0);
  p.cell_size_mm = material.cell_size_mm;
  return p;
}

std::vector<Pattern> sweep_variants(const Pattern& base, const SweepGrid& grid, const SweepMaterial& material,
                                    TopologySweep* counts) {
  if (grid.offsets.empty() || grid.thicknesses_mm.empty() || grid.variants < 1 || grid.attempts < 1)
    throw InputError("sweep grid: offsets, thicknesses, variants and attempts must not be empty or zero");
  // Mixed-radix digits: one per node orbit with offsets, over the grid's offset tuples that are
  // points of the node's simplex within the offset bounds (the implied first barycentric
  // coordinate 1 − Σ included: a face node's pair (0.8, 0.8) is no point of its face, so it is
  // not drawn), then one per node orbit's thickness (radix = #thicknesses).
  const std::vector<int> used = base.node_orbits();
  std::vector<std::vector<std::vector<double>>> tuples;  // per orbit with offsets
  for (int n : used) {
    const int dofs = base_nodes()[n].dofs();
    if (dofs == 0) continue;
    std::vector<std::vector<double>> valid;
    std::vector<size_t> digit(dofs, 0);
    for (;;) {
      std::vector<double> t(dofs);
      double rest = 1.0;
      for (int k = 0; k < dofs; ++k) rest -= (t[k] = grid.offsets[digit[k]]);
      if (rest >= base.bounds.offset_min - 1e-12 && rest <= base.bounds.offset_max + 1e-12) valid.push_back(std::move(t));
      int k = 0;
      while (k < dofs && ++digit[k] == grid.offsets.size()) digit[k++] = 0;
      if (k == dofs) break;
    }
    tuples.push_back(std::move(valid));
  }
  const int offset_digits = static_cast<int>(tuples.size());
  const int thickness_digits = static_cast<int>(base.thickness_mm.size());
  std::vector<std::uint64_t> radix;
  for (const auto& t : tuples) radix.push_back(t.size());
  radix.insert(radix.end(), thickness_digits, grid.thicknesses_mm.size());
  for (auto r : radix)
    if (r == 0) return {};  // a node with no grid point on its simplex
  long double size_ld = 1;
  for (auto r : radix) size_ld *= r;
  const std::uint64_t size = static_cast<std::uint64_t>(std::min<long double>(size_ld, 1e18L));
  if (counts) counts->grid_points = static_cast<double>(size_ld);
  // Affine permutation k -> (a k + b) mod size, a coprime to size: visits every point once.
  std::uint64_t a = 2654435761ull % size;
  if (a == 0) a = 1;
  while (std::gcd(a, size) != 1) ++a;
  const std::uint64_t b = size / 3;
  const std::uint64_t tries =
      std::min<std::uint64_t>(size, static_cast<std::uint64_t>(grid.variants) * static_cast<std::uint64_t>(grid.attempts));
  std::vector<Pattern> out;
  for (std::uint64_t k = 0; k < tries && static_cast<int>(out.size()) < grid.variants; ++k) {
    std::uint64_t index = static_cast<std::uint64_t>((static_cast<unsigned __int128>(a) * k + b) % size);
    std::vector<double> params;
    for (size_t d = 0; d < radix.size(); ++d) {
      const int digit = static_cast<int>(index % radix[d]);
      index /= radix[d];
      if (static_cast<int>(d) < offset_digits)
        params.insert(params.end(), tuples[d][digit].begin(), tuples[d][digit].end());
      else
        params.push_back(grid.thicknesses_mm[digit] * base.cell_size_mm / material.cell_size_mm);
    }
    if (counts) ++counts->tried;
    Pattern p = base;
    try {
      p.set_parameters(params);
    } catch (const InputError&) {
      if (counts) ++counts->inadmissible;
      continue;
    }
    if (!inadmissible_reason(p, material.cell_size_mm, material.d_min_mm).empty()) {
      if (counts) ++counts->inadmissible;
      continue;
    }
    out.push_back(std::move(p));
  }
  return out;
}

TopologySweep sweep_topology(const EnumeratedTopology& topology, const SweepGrid& grid,
                             const SweepMaterial& material) {
  const auto t0 = std::chrono::steady_clock::now();
  TopologySweep sweep;
  sweep.topology = topology.id;
  const Pattern base = topology_pattern(topology, material);
  PatternGradientOptions g;
  g.youngs_modulus_mpa = material.youngs_modulus_mpa;
  g.poisson_ratio = material.poisson_ratio;
  g.resolution = grid.resolution;
  g.cell_size_mm = material.cell_size_mm;
  g.derivatives = false;
  g.stop_at_voids = true;  // such points are counted as failed below
  for (const Pattern& p : sweep_variants(base, grid, material, &sweep)) {
    try {
      const PatternGradient h = pattern_gradient(p, g);
      if (h.enclosed_voids > 0 || !h.S.allFinite()) {
        ++sweep.failed;
        continue;
      }
      const FitIterate d = describe_compliance(h.S);
      SweepPoint point;
      point.topology = topology.id;
      point.parameters = p.parameters();
      point.E = d.E;
      point.nu = d.nu;
      point.G = d.G;
      point.anisotropy = d.anisotropy;
      point.volume_fraction = h.volume_fraction;
      if (!(point.E > 0) || !std::isfinite(point.anisotropy)) {
        ++sweep.failed;
        continue;
      }
      sweep.points.push_back(std::move(point));
    } catch (const InputError&) {
      ++sweep.failed;  // the material does not connect into one solid
    }
  }
  sweep.seconds = seconds_since(t0);
  return sweep;
}

SweepGrid with_thicknesses(const SweepGrid& grid, std::vector<double> thicknesses_mm, int variants) {
  SweepGrid g = grid;
  g.thicknesses_mm = std::move(thicknesses_mm);
  g.variants = variants;
  return g;
}

TopologySweep sweep_topology(const EnumeratedTopology& topology, const std::vector<SweepGrid>& grids,
                             const SweepMaterial& material) {
  TopologySweep all;
  all.topology = topology.id;
  for (const SweepGrid& g : grids) {
    const TopologySweep s = sweep_topology(topology, g, material);
    all.grid_points += s.grid_points;
    all.tried += s.tried;
    all.inadmissible += s.inadmissible;
    all.failed += s.failed;
    all.seconds += s.seconds;
    all.points.insert(all.points.end(), s.points.begin(), s.points.end());
  }
  return all;
}

}  // namespace fabkit::texture
