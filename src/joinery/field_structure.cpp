#include "joinery/field_structure.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/error.h"
#include "core/spatial.h"

namespace fabkit::joinery {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Carves out of `slice` every point closer than λ to the segment (thesis §3.5.3, Split(s, ℓ)).
void split(Slice& slice, const Vec3& a, const Vec3& b, double lambda) {
  const Polygon2 seg = {slice.plane.to_2d(a), slice.plane.to_2d(b)};
  slice.region = polygon_difference(slice.region, offset_polyline(seg, false, lambda));
}

// Perfect fits: Λ = 0 (all insertion directions parallel, thesis Table 3.1); and Λ > 45°.
// Over the slices that are kept (non-empty).
void count_fits(const std::vector<double>& divergence, const std::vector<Slice>& slices, int& fits, int& over45) {
  fits = over45 = 0;
  for (size_t i = 0; i < divergence.size(); ++i) {
    if (slices[i].region.empty()) continue;
    fits += divergence[i] <= 1e-9;
    over45 += divergence[i] > kPi / 4;
  }
}

}  // namespace

FieldStructure build_field_structure(const Mesh& mesh, const Topology& topology, const Sampling& sampling,
                                     const FieldStructureOptions& options, double surface_tol_mm) {
  if (!(options.depth_mm > 0) || !(options.thickness_mm > 0))
    throw InputError("joinery: ribbon depth and thickness must be positive");
  FieldStructure out;
  const int n = static_cast<int>(sampling.traces.size());
  auto& slices = out.structure.slices;
  slices.resize(n);
  for (int i = 0; i < n; ++i) {
    const Trace& t = sampling.traces[i];
    Slice& s = slices[i];
    s.id = i;
    s.plane = t.plane;
    const Polygons2 section = cross_section(mesh, topology, s.plane);
    Polygon2 curve;
    for (const Vec3& p : t.curve.points) curve.push_back(s.plane.to_2d(p));
    s.region = ribbon_region(section, curve, t.closed, options.depth_mm);
  }
  const SpatialIndex index(mesh);

  struct Candidate {
    int i, j;
    Vec3 outer, inner;
    double angle;
  };
  std::vector<Candidate> proper;
  std::vector<int> joints_of(n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      for (const Joint& jt : slice_joints(slices[i], slices[j], options.min_joint_mm)) {
        // Proper segments have an end on the surface (where the two traces cross).
        const double d_start = index.closest_point(jt.start).distance;
        const double d_end = index.closest_point(jt.end).distance;
        const double lambda = slit_width(jt.angle_rad, options.thickness_mm);
        if (std::min(d_start, d_end) > surface_tol_mm) {
          // Improper (§3.5.4): the ribbons meet only inside the volume. Split both.
          split(slices[i], jt.start, jt.end, lambda);
          split(slices[j], jt.start, jt.end, lambda);
          ++out.improper_removed;
          continue;
        }
        const bool start_outer = d_start <= d_end;
        proper.push_back({i, j, start_outer ? jt.start : jt.end, start_outer ? jt.end : jt.start, jt.angle_rad});
        ++joints_of[i];
        ++joints_of[j];
      }
    }
  // Double intersections (§3.5.5): keep the longest segment of a pair; split the others away on
  // the slice with more intersections.
  std::map<std::pair<int, int>, std::vector<int>> by_pair;
  for (int k = 0; k < static_cast<int>(proper.size()); ++k) by_pair[{proper[k].i, proper[k].j}].push_back(k);
  std::vector<char> keep(proper.size(), 1);
  for (auto& [pair, list] : by_pair) {
    if (list.size() < 2) continue;
    std::sort(list.begin(), list.end(), [&](int x, int y) {
      return (proper[x].inner - proper[x].outer).norm() > (proper[y].inner - proper[y].outer).norm();
    });
    for (size_t k = 1; k < list.size(); ++k) {
      const Candidate& c = proper[list[k]];
      const int victim = joints_of[c.i] >= joints_of[c.j] ? c.i : c.j;
      split(slices[victim], c.outer, c.inner, slit_width(c.angle, options.thickness_mm));
      keep[list[k]] = 0;
      ++out.double_removed;
    }
  }
  // Keep the largest connected group of slices; the others could not be assembled onto it.
  {
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&parent](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (size_t k = 0; k < proper.size(); ++k)
      if (keep[k]) parent[find(proper[k].i)] = find(proper[k].j);
    std::vector<double> size(n, 0.0);
    for (int i = 0; i < n; ++i) size[find(i)] += std::abs(signed_area(slices[i].region));
    const int main = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
    for (int i = 0; i < n; ++i)
      if (find(i) != main && !slices[i].region.empty()) {
        slices[i].region.clear();
        ++out.dropped_slices;
      }
    for (size_t k = 0; k < proper.size(); ++k)
      if (find(proper[k].i) != main) keep[k] = 0;
  }
  // The slice graph over the kept segments (direction: from the surface inwards).
  std::vector<GraphEdge> edges;
  std::vector<int> edge_candidate;
  for (int k = 0; k < static_cast<int>(proper.size()); ++k) {
    if (!keep[k]) continue;
    const Vec3 d = proper[k].inner - proper[k].outer;
    if (d.norm() < 1e-9) continue;
    edges.push_back({proper[k].i, proper[k].j, d.normalized()});
    edge_candidate.push_back(k);
  }
  GraphOptions initial = options.graph;
  initial.max_flips = 0;
  const SliceGraph before = build_slice_graph(n, edges, initial);
  out.graph = build_slice_graph(n, edges, options.graph);
  count_fits(before.node_divergence(), slices, out.perfect_fits_before, out.over_45_before);
  count_fits(out.graph.node_divergence(), slices, out.perfect_fits_after, out.over_45_after);
  // Assembly order (after §3.6): among the slices whose every support is already placed, the one
  // nearest to the previous slice (so the builder works locally), starting with the slice that has
  // the most intersections.
  if (out.graph.acyclic()) {
    std::vector<int> waiting(n, 0), degree(n, 0);
    std::vector<std::vector<int>> supported(n);  // head → tails that plug onto it
    for (size_t e = 0; e < edges.size(); ++e) {
      const int t = out.graph.forward[e] ? edges[e].a : edges[e].b;
      const int h = out.graph.forward[e] ? edges[e].b : edges[e].a;
      ++waiting[t];
      supported[h].push_back(t);
      ++degree[t];
      ++degree[h];
    }
    std::vector<Vec3> centre(n, Vec3::Zero());
    for (int i = 0; i < n; ++i) {
      Vec2 c = Vec2::Zero();
      int k = 0;
      for (const Polygon2& ring : slices[i].region)
        for (const Vec2& q : ring) {
          c += q;
          ++k;
        }
      centre[i] = slices[i].plane.to_3d(k ? Vec2(c / k) : Vec2::Zero());
    }
    std::vector<char> placed(n, 0);
    int previous = -1;
    for (int step = 0; step < n; ++step) {
      int best = -1;
      double best_key = 1e300;
      for (int v = 0; v < n; ++v) {
        if (placed[v] || waiting[v] != 0) continue;
        const double key = previous < 0 ? -degree[v] : (centre[v] - centre[previous]).norm();
        if (key < best_key) {
          best_key = key;
          best = v;
        }
      }
      if (best < 0) break;
      placed[best] = 1;
      for (int t : supported[best]) --waiting[t];
      if (!slices[best].region.empty()) {
        out.order.push_back(best);
        previous = best;
      }
    }
  }
  // Joints for the slits: a (the tail) plugs onto b, moving inwards: a is slit at its inner side.
  for (size_t e = 0; e < edges.size(); ++e) {
    const Candidate& c = proper[edge_candidate[e]];
    Joint j;
    const bool forward = out.graph.forward[e];
    j.a = forward ? edges[e].a : edges[e].b;
    j.b = forward ? edges[e].b : edges[e].a;
    j.start = c.outer;
    j.end = c.inner;
    j.direction = edges[e].direction;
    j.angle_rad = c.angle;
    out.structure.joints.push_back(j);
  }
  return out;
}

}  // namespace fabkit::joinery
