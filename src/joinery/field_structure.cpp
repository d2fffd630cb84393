#include "joinery/field_structure.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "core/spatial.h"
#include "core/union_find.h"
#include "joinery/isoperimetric.h"

namespace fabkit::joinery {

namespace {

// Carves out of `region` every point closer than λ to the segment (thesis §3.5.3, Split(s, ℓ)).
void carve(Slice& slice, const Vec3& a, const Vec3& b, double lambda) {
  const Polygon2 seg = {slice.plane.to_2d(a), slice.plane.to_2d(b)};
  slice.region = polygon_difference(slice.region, offset_polyline(seg, false, lambda));
}

struct Box {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  bool overlaps(const Box& o) const { return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all(); }
};

Box box_of(const Slice& s) {
  Box b;
  for (const Polygon2& ring : s.region)
    for (const Vec2& q : ring) {
      const Vec3 p = s.plane.to_3d(q);
      b.lo = b.lo.cwiseMin(p);
      b.hi = b.hi.cwiseMax(p);
    }
  b.lo.array() -= 1.0;
  b.hi.array() += 1.0;
  return b;
}

// All intersection segments between the slices, oriented from the surface inwards (start = the
// end nearer the surface). Improper ones (§3.5.4: no end on the surface) go to `improper`.
struct Finder {
  const SpatialIndex& index;
  double min_joint_mm, surface_tol_mm, thickness_mm;

  void operator()(const std::vector<Slice>& slices, std::vector<Joint>& proper, std::vector<Joint>* improper) const {
    proper.clear();
    std::vector<Box> boxes(slices.size());
    for (size_t i = 0; i < slices.size(); ++i) boxes[i] = box_of(slices[i]);
    for (size_t i = 0; i < slices.size(); ++i)
      for (size_t j = i + 1; j < slices.size(); ++j) {
        if (slices[i].region.empty() || slices[j].region.empty() || !boxes[i].overlaps(boxes[j])) continue;
        for (Joint jt : slice_joints(slices[i], slices[j], min_joint_mm, Vec3::UnitZ(), thickness_mm)) {
          const double d_start = index.closest_point(jt.start).distance;
          const double d_end = index.closest_point(jt.end).distance;
          if (std::min(d_start, d_end) > surface_tol_mm) {
            if (improper) improper->push_back(jt);
            continue;
          }
          if (d_end < d_start) {
            std::swap(jt.start, jt.end);
            jt.direction = -jt.direction;
          }
          proper.push_back(jt);
        }
      }
  }
};

// Arclength parameter of the point of a polyline nearest to p.
double curve_parameter(const Polygon2& curve, bool closed, const Vec2& p) {
  double best = 1e300, best_s = 0.0, s = 0.0;
  const size_t m = curve.size();
  for (size_t i = 0; i + (closed ? 0 : 1) < m; ++i) {
    const Vec2& a = curve[i];
    const Vec2& b = curve[(i + 1) % m];
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).squaredNorm();
    if (d < best) {
      best = d;
      best_s = s + t * std::sqrt(len2);
    }
    s += std::sqrt(len2);
  }
  return best_s;
}

// The point at arclength s of a polyline, with its unit tangent.
std::pair<Vec2, Vec2> curve_point(const Polygon2& curve, bool closed, double s) {
  const size_t m = curve.size();
  for (size_t i = 0; i + (closed ? 0 : 1) < m; ++i) {
    const Vec2& a = curve[i];
    const Vec2& b = curve[(i + 1) % m];
    const double len = (b - a).norm();
    if (s <= len || i + (closed ? 1 : 2) >= m) {
      const Vec2 t = len > 0 ? Vec2((b - a) / len) : Vec2(1, 0);
      return {a + std::clamp(s, 0.0, len) * t, t};
    }
    s -= len;
  }
  return {curve.front(), Vec2(1, 0)};
}

bool has_hole(const Polygons2& region) {
  for (const Polygon2& ring : region)
    if (signed_area(ring) < 0) return true;
  return false;
}

// The joints of every piece sorted along its trace, by the parameter of the surface end.
std::vector<std::vector<std::pair<double, int>>> joints_along(const Structure& s, const std::vector<Polygon2>& curves,
                                                              const std::vector<char>& closed) {
  std::vector<std::vector<std::pair<double, int>>> along(s.slices.size());
  for (int k = 0; k < static_cast<int>(s.joints.size()); ++k) {
    const Joint& j = s.joints[k];
    for (int p : {j.a, j.b}) {
      const Slice& piece = s.slices[p];
      const int src = piece.source >= 0 ? piece.source : piece.id;
      along[p].push_back({curve_parameter(curves[src], closed[src], piece.plane.to_2d(j.start)), k});
    }
  }
  for (auto& list : along) std::sort(list.begin(), list.end());
  return along;
}

struct HValue {
  double value = 0, lower = 0;
  bool exact = false;
  int nodes = 0, arcs = 0;
};

// h of the intersection graph restricted to the active pieces (nodes = their joints).
HValue h_of(const Structure& s, const std::vector<Polygon2>& curves, const std::vector<char>& closed,
            const std::vector<char>& active, const IsoperimetricOptions& iso = {}) {
  const auto arcs = intersection_graph(s, curves, closed, active);
  std::vector<int> node(s.joints.size(), -1);
  int n = 0;
  for (size_t k = 0; k < s.joints.size(); ++k)
    if (active[s.joints[k].a] && active[s.joints[k].b]) node[k] = n++;
  std::vector<std::array<int, 2>> edges;
  for (const auto& e : arcs) edges.push_back({node[e[0]], node[e[1]]});
  const IsoperimetricResult r = isoperimetric_number(n, edges, iso);
  return {r.value, r.lower_bound, r.exact, n, static_cast<int>(edges.size())};
}

// Keeps the largest connected group of pieces (by area); empties the others. Returns how many
// non-empty pieces were emptied.
int keep_largest_group(Structure& s) {
  const int n = static_cast<int>(s.slices.size());
  UnionFind groups(n);
  for (const Joint& j : s.joints) groups.unite(j.a, j.b);
  std::vector<double> size(n, 0.0);
  for (int i = 0; i < n; ++i) size[groups.find(i)] += std::abs(signed_area(s.slices[i].region));
  const int main = n ? static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin()) : 0;
  int dropped = 0;
  for (int i = 0; i < n; ++i)
    if (groups.find(i) != main && !s.slices[i].region.empty()) {
      s.slices[i].region.clear();
      ++dropped;
    }
  std::vector<Joint> kept;
  for (const Joint& j : s.joints)
    if (groups.find(j.a) == main) kept.push_back(j);
  s.joints = std::move(kept);
  return dropped;
}

// Removes empty pieces and renumbers (joints follow).
void compact(Structure& s, std::vector<char>& sink) {
  std::vector<int> map(s.slices.size(), -1);
  Structure out;
  std::vector<char> out_sink;
  for (size_t i = 0; i < s.slices.size(); ++i) {
    if (s.slices[i].region.empty()) continue;
    map[i] = static_cast<int>(out.slices.size());
    out.slices.push_back(s.slices[i]);
    out.slices.back().id = map[i];
    out_sink.push_back(sink[i]);
  }
  for (Joint j : s.joints) {
    if (map[j.a] < 0 || map[j.b] < 0) continue;
    j.a = map[j.a];
    j.b = map[j.b];
    out.joints.push_back(j);
  }
  s = std::move(out);
  sink = std::move(out_sink);
}

std::vector<GraphEdge> graph_edges(const Structure& s) {
  std::vector<GraphEdge> edges;
  for (const Joint& j : s.joints) edges.push_back({j.a, j.b, j.direction});
  return edges;
}

// Perfect fits: Λ = 0 (all insertion directions parallel, thesis Table 3.1); and Λ > 45°.
void count_fits(const std::vector<double>& divergence, int& fits, int& over45) {
  fits = over45 = 0;
  for (double d : divergence) {
    fits += d <= 1e-9;
    over45 += d > std::numbers::pi / 4 + 1e-12;
  }
}

SliceGraph oriented(const Structure& s, const std::vector<char>& sink, const GraphOptions& options) {
  GraphOptions o = options;
  o.fixed_sinks = sink;  // parts of a split piece stay what it was; nothing else becomes a sink
  return build_slice_graph(static_cast<int>(s.slices.size()), graph_edges(s), o);
}

// Candidate splits of piece p (thesis §3.5.3, §3.5.6): carving around one of its segments (the
// thesis' Split(p, ℓ)), or cutting its ribbon across between two consecutive joints (keeps all
// joints). Each candidate is the piece's new region.
std::vector<Polygons2> split_candidates(const Structure& s, int p, const std::vector<Polygon2>& curves,
                                        const std::vector<char>& closed, double thickness_mm, double gap_mm,
                                        double depth_mm) {
  const Slice& piece = s.slices[p];
  const int src = piece.source >= 0 ? piece.source : piece.id;
  std::vector<Polygons2> out;
  std::vector<std::pair<double, int>> mine;
  for (int k = 0; k < static_cast<int>(s.joints.size()); ++k) {
    const Joint& j = s.joints[k];
    if (j.a != p && j.b != p) continue;
    Slice copy = piece;
    carve(copy, j.start, j.end, slit_width(j.angle_rad, thickness_mm));
    out.push_back(copy.region);
    mine.push_back({curve_parameter(curves[src], closed[src], piece.plane.to_2d(j.start)), k});
  }
  std::sort(mine.begin(), mine.end());
  // On a closed trace the material between two joints may lie either way round: try both arcs
  // (a cut through a gap changes nothing and is rejected by the caller).
  for (size_t i = 0; i + (closed[src] ? 0 : 1) < mine.size() && mine.size() >= 2; ++i) {
    const double s0 = mine[i].first;
    double s1 = mine[(i + 1) % mine.size()].first;
    double total = 0.0;
    for (size_t q = 0; q + (closed[src] ? 0 : 1) < curves[src].size(); ++q)
      total += (curves[src][(q + 1) % curves[src].size()] - curves[src][q]).norm();
    if (s1 <= s0) s1 += total;
    if (s1 - s0 < 2 * thickness_mm) continue;
    const auto [c, t] = curve_point(curves[src], closed[src], std::fmod(0.5 * (s0 + s1), std::max(total, 1e-9)));
    Vec2 nrm(-t.y(), t.x());
    if (!region_contains(piece.region, c + 0.5 * depth_mm * nrm)) nrm = -nrm;
    const Polygon2 cut = {c - 2.0 * nrm, c + 3.0 * depth_mm * nrm};
    Slice copy = piece;
    copy.region = polygon_difference(copy.region, offset_polyline(cut, false, 0.5 * gap_mm));
    out.push_back(copy.region);
  }
  return out;
}

struct SplitResult {
  Structure structure;
  std::vector<char> sink;
  SliceGraph graph;
  std::vector<double> divergence;
  HValue h;
};

}  // namespace

std::vector<std::array<int, 2>> intersection_graph(const Structure& structure, const std::vector<Polygon2>& curves,
                                                   const std::vector<char>& closed, const std::vector<char>& active) {
  std::vector<std::array<int, 2>> arcs;
  const auto along = joints_along(structure, curves, closed);
  for (size_t p = 0; p < structure.slices.size(); ++p) {
    if (!active[p]) continue;
    std::vector<int> list;
    for (const auto& [t, k] : along[p])
      if (active[structure.joints[k].a] && active[structure.joints[k].b]) list.push_back(k);
    for (size_t i = 0; i + 1 < list.size(); ++i) arcs.push_back({list[i], list[i + 1]});
    const Slice& piece = structure.slices[p];
    const int src = piece.source >= 0 ? piece.source : piece.id;
    if (list.size() > 2 && closed[src] && has_hole(piece.region)) arcs.push_back({list.back(), list.front()});
  }
  return arcs;
}

FieldStructure build_field_structure(const Mesh& mesh, const Topology& topology, const Sampling& sampling,
                                     const FieldStructureOptions& options, double surface_tol_mm) {
  if (!(options.depth_mm > 0) || !(options.thickness_mm > 0))
    throw InputError("joinery: ribbon depth and thickness must be positive");
  FieldStructure out;
  const int n = static_cast<int>(sampling.traces.size());
  for (int id : options.sinks)
    if (id < 0 || id >= n) throw InputError("--sink: slice " + std::to_string(id + 1) + " does not exist (1.." + std::to_string(n) + ")");
  for (int id : options.splits)
    if (id < 0 || id >= n) throw InputError("--split: slice " + std::to_string(id + 1) + " does not exist (1.." + std::to_string(n) + ")");
  const double tau = options.thickness_mm;
  const double gap = options.cut_gap_mm > 0 ? options.cut_gap_mm : tau;
  Structure slices;
  std::vector<Polygon2> curves(n);
  std::vector<char> closed(n);
  slices.slices.resize(n);
  for (int i = 0; i < n; ++i) {
    const Trace& t = sampling.traces[i];
    Slice& s = slices.slices[i];
    s.id = i;
    s.source = i;
    s.plane = t.plane;
    const Polygons2 section = cross_section(mesh, topology, s.plane);
    for (const Vec3& p : t.curve.points) curves[i].push_back(s.plane.to_2d(p));
    closed[i] = t.closed;
    s.region = ribbon_region(section, curves[i], t.closed, options.depth_mm);
  }
  const SpatialIndex index(mesh);
  const Finder finder{index, options.min_joint_mm, surface_tol_mm, tau};

  // Improper intersections (§3.5.4): the ribbons meet only inside the volume. Split both.
  std::vector<Joint> improper;
  finder(slices.slices, slices.joints, &improper);
  for (const Joint& j : improper) {
    const double lambda = slit_width(j.angle_rad, tau);
    carve(slices.slices[j.a], j.start, j.end, lambda);
    carve(slices.slices[j.b], j.start, j.end, lambda);
  }
  out.improper_removed = static_cast<int>(improper.size());
  if (!improper.empty()) finder(slices.slices, slices.joints, nullptr);
  // Very oblique crossings (beyond the thesis): below min_joint_angle the slit a plate needs
  // grows as τ(1 + cos α)/sin α (11 mm at 30° for 3 mm sheet) and cuts narrow ribbons apart,
  // for a weak grip. Such crossings are split away from the later-placed slice (the earlier one
  // was sampled first: longer, and the later was accepted as stable against the earlier ones).
  if (options.min_joint_angle_rad > 0) {
    bool any = false;
    for (const Joint& j : slices.joints)
      if (j.angle_rad < options.min_joint_angle_rad) {
        carve(slices.slices[std::max(j.a, j.b)], j.start, j.end, slit_width(j.angle_rad, tau));
        ++out.oblique_removed;
        any = true;
      }
    if (any) finder(slices.slices, slices.joints, nullptr);
  }

  // Sinks of the slice graph (§3.5.1), chosen on the slices before the splits so the double
  // intersections can spare them (§3.5.5).
  std::vector<char> slice_sink(n, 0);
  {
    std::vector<GraphEdge> edges;
    std::map<std::pair<int, int>, int> seen;
    for (const Joint& j : slices.joints)
      if (seen[{j.a, j.b}]++ == 0) edges.push_back({j.a, j.b, j.direction});
    SinkSetOptions so = options.graph.sinks;
    so.forced = options.sinks;
    for (int v : find_sink_set(n, edges, so)) slice_sink[v] = 1;
  }

  // Double intersections (§3.5.5): while some pair of slices meets more than once, apply the
  // carving (slice × segment of the pair) that leaves the intersection graph of the pieces with
  // the highest isoperimetric number; ties: the non-sink slice with more intersections.
  IsoperimetricOptions quick;
  quick.exact_max_nodes = 16;
  for (int guard = 0; guard < 4 * n + 16; ++guard) {
    std::map<std::pair<int, int>, std::vector<int>> by_pair;
    for (int k = 0; k < static_cast<int>(slices.joints.size()); ++k)
      by_pair[{slices.joints[k].a, slices.joints[k].b}].push_back(k);
    std::vector<int> count(n, 0);
    for (const Joint& j : slices.joints) ++count[j.a], ++count[j.b];
    const std::vector<int>* doubled = nullptr;
    for (const auto& [pair, list] : by_pair)
      if (list.size() > 1) {
        doubled = &list;
        break;
      }
    if (!doubled) break;
    double best_h = -1;
    std::tuple<int, int, int> best_key{0, 0, 0};
    Structure best;
    for (int k : *doubled)
      for (int victim : {slices.joints[k].a, slices.joints[k].b}) {
        Structure trial = slices;
        const Joint& j = slices.joints[k];
        carve(trial.slices[victim], j.start, j.end, slit_width(j.angle_rad, tau));
        finder(trial.slices, trial.joints, nullptr);
        const Structure pieces = explode_pieces(trial);
        const double h = h_of(pieces, curves, closed, std::vector<char>(pieces.slices.size(), 1), quick).value;
        const std::tuple<int, int, int> key{!slice_sink[victim], count[victim], -k};
        if (h > best_h + 1e-12 || (std::abs(h - best_h) <= 1e-12 && key > best_key)) {
          best_h = h;
          best_key = key;
          best = std::move(trial);
        }
      }
    slices = std::move(best);
    ++out.double_removed;
  }

  // Pieces: the slice graph's nodes from here on (a piece is what the maker holds).
  Structure s = explode_pieces(slices);
  std::vector<char> sink(s.slices.size(), 0);
  for (const Slice& p : s.slices) sink[p.id] = slice_sink[p.source];
  out.dropped_pieces = keep_largest_group(s);
  compact(s, sink);
  {
    // The sinks must stay independent and maximal among the pieces.
    GraphOptions go = options.graph;
    SinkSetOptions so = go.sinks;
    so.forced.clear();
    for (size_t i = 0; i < sink.size(); ++i)
      if (sink[i]) so.forced.push_back(static_cast<int>(i));
    for (int v : find_sink_set(static_cast<int>(s.slices.size()), graph_edges(s), so)) sink[v] = 1;
  }
  {
    GraphOptions initial = options.graph;
    initial.max_flips = 0;
    count_fits(oriented(s, sink, initial).node_divergence(), out.perfect_fits_before, out.over_45_before);
  }

  // Splits that lower divergence (§3.5.6), then the user's forced splits (§3.7): of the candidate
  // splits of the worst piece that bring all its parts under the threshold, the one with the
  // highest isoperimetric number; the structure must stay one connected group and every part
  // must keep a joint.
  SliceGraph graph = oriented(s, sink, options.graph);
  std::vector<double> div = graph.node_divergence();
  HValue h_now = h_of(s, curves, closed, std::vector<char>(s.slices.size(), 1), quick);
  const double h_start = h_now.value;
  int fits_now = 0, over_now = 0;
  count_fits(div, fits_now, over_now);
  // Phase 1 accepts a split that lowers the number of pieces over the threshold; phase 2 one that
  // adds perfect fits without adding pieces over it; a forced split anything that keeps the rest.
  enum class Goal { kLowerDivergence, kPerfectFits, kForced };
  const auto try_split = [&](int p, Goal goal, double min_h) -> bool {
    bool found = false;
    SplitResult best;
    int best_fits = 0, best_over = 0;
    for (Polygons2& region : split_candidates(s, p, curves, closed, tau, gap, options.depth_mm)) {
      Structure trial = s;
      trial.slices[p].region = std::move(region);
      // Joints of the piece with the others, found again (a carving removes one).
      std::vector<Joint> kept;
      for (const Joint& j : trial.joints)
        if (j.a != p && j.b != p) kept.push_back(j);
      const Box bp = box_of(trial.slices[p]);
      for (int q = 0; q < static_cast<int>(trial.slices.size()); ++q) {
        if (q == p || !bp.overlaps(box_of(trial.slices[q]))) continue;
        const Slice &x = trial.slices[std::min(p, q)], &y = trial.slices[std::max(p, q)];
        for (Joint jt : slice_joints(x, y, options.min_joint_mm, Vec3::UnitZ(), tau)) {
          const double d0 = index.closest_point(jt.start).distance, d1 = index.closest_point(jt.end).distance;
          if (std::min(d0, d1) > surface_tol_mm) continue;
          if (d1 < d0) {
            std::swap(jt.start, jt.end);
            jt.direction = -jt.direction;
          }
          kept.push_back(jt);
        }
      }
      trial.joints = std::move(kept);
      const int before = static_cast<int>(trial.slices.size());
      Structure exploded = explode_pieces(trial);
      const int parts = static_cast<int>(exploded.slices.size()) - before + 1;
      if (parts < 2) continue;
      // explode_pieces keeps the order: the parts of p sit where p was.
      std::vector<char> tsink;
      for (int q = 0; q < before; ++q) tsink.insert(tsink.end(), q == p ? parts : 1, sink[q]);
      if (keep_largest_group(exploded) > 0) continue;  // a part would hang loose
      SliceGraph g = oriented(exploded, tsink, options.graph);
      if (!g.acyclic()) continue;
      const std::vector<double> d = g.node_divergence();
      int fits = 0, over = 0;
      count_fits(d, fits, over);
      if (goal == Goal::kLowerDivergence && over >= over_now) continue;
      if (goal == Goal::kPerfectFits && (over > over_now || fits - parts + 1 <= fits_now)) continue;
      const HValue h = h_of(exploded, curves, closed, std::vector<char>(exploded.slices.size(), 1), quick);
      if (h.value < min_h || (found && h.value <= best.h.value)) continue;
      best = {std::move(exploded), std::move(tsink), std::move(g), d, h};
      best_fits = fits;
      best_over = over;
      found = true;
    }
    if (!found) return false;
    s = std::move(best.structure);
    sink = std::move(best.sink);
    graph = std::move(best.graph);
    div = std::move(best.divergence);
    h_now = best.h;
    fits_now = best_fits;
    over_now = best_over;
    return true;
  };
  const auto split_worst = [&](Goal goal, double above, double min_h) {
    for (int guard = 0; guard < 4 * static_cast<int>(s.slices.size()) + 16; ++guard) {
      std::vector<int> candidates;
      for (int p = 0; p < static_cast<int>(s.slices.size()); ++p)
        if (!sink[p] && div[p] > above) candidates.push_back(p);
      std::sort(candidates.begin(), candidates.end(), [&](int x, int y) { return div[x] > div[y]; });
      bool split = false;
      for (int p : candidates)
        if ((split = try_split(p, goal, min_h))) break;
      if (!split) break;
      ++out.divergence_splits;
    }
  };
  split_worst(Goal::kLowerDivergence, options.split_divergence_rad + 1e-12, 0.0);
  if (options.perfect_fit_min_h_ratio > 0)
    split_worst(Goal::kPerfectFits, 1e-9, options.perfect_fit_min_h_ratio * h_start);
  for (int src : options.splits) {
    bool done = false;
    for (int p = 0; p < static_cast<int>(s.slices.size()) && !done; ++p)
      if (s.slices[p].source == src) done = try_split(p, Goal::kForced, 0.0);
    if (!done)
      throw InfeasibleError("--split: slice " + std::to_string(src + 1) +
                            " cannot be split without leaving a part with no joint or disconnecting the structure");
    ++out.user_splits;
  }
  count_fits(div, out.perfect_fits_after, out.over_45_after);

  // Assembly order by greedy removal (§3.6): from the finished structure, remove the piece that
  // nothing remaining plugs onto and whose removal leaves the intersection graph with the highest
  // isoperimetric number; ties: fewest outgoing arcs, then nearest to the piece removed before.
  // The reversed removal sequence is the assembly order.
  const int m = static_cast<int>(s.slices.size());
  if (graph.acyclic()) {
    std::vector<int> tails_left(m, 0), outgoing(m, 0);
    std::vector<std::vector<int>> heads(m);
    for (size_t e = 0; e < graph.edges.size(); ++e) {
      const int t = graph.forward[e] ? graph.edges[e].a : graph.edges[e].b;
      const int hd = graph.forward[e] ? graph.edges[e].b : graph.edges[e].a;
      ++tails_left[hd];
      ++outgoing[t];
      heads[t].push_back(hd);
    }
    std::vector<Vec3> centre(m, Vec3::Zero());
    for (int i = 0; i < m; ++i) {
      const Box b = box_of(s.slices[i]);
      centre[i] = 0.5 * (b.lo + b.hi);
    }
    IsoperimetricOptions fast;
    fast.exact_max_nodes = 12;
    fast.local_search_rounds = 2;
    std::vector<char> active(m, 1);
    std::vector<int> removal;
    int previous = -1;
    for (int step = 0; step < m; ++step) {
      int best = -1;
      std::tuple<double, int, double> best_key{-1e300, 0, 0};
      for (int v = 0; v < m; ++v) {
        if (!active[v] || tails_left[v] != 0) continue;
        active[v] = 0;
        const double h = m - step > 2 ? h_of(s, curves, closed, active, fast).value : 0.0;
        active[v] = 1;
        const double dist = previous < 0 ? 0.0 : (centre[v] - centre[previous]).norm();
        const std::tuple<double, int, double> key{std::round(h * 1e9) / 1e9, -outgoing[v], -dist};
        if (best < 0 || key > best_key) {
          best_key = key;
          best = v;
        }
      }
      if (best < 0) break;
      active[best] = 0;
      for (int hd : heads[best]) --tails_left[hd];
      removal.push_back(best);
      previous = best;
    }
    out.order.assign(removal.rbegin(), removal.rend());
  }
  const HValue final_h = h_of(s, curves, closed, std::vector<char>(m, 1));
  out.isoperimetric_number = final_h.value;
  out.isoperimetric_exact = final_h.exact;
  out.isoperimetric_lower_bound = final_h.lower;
  out.intersection_nodes = final_h.nodes;
  out.intersection_arcs = final_h.arcs;

  // Joints oriented by the graph: a (the tail) plugs onto b.
  for (size_t e = 0; e < s.joints.size(); ++e)
    if (!graph.forward[e]) std::swap(s.joints[e].a, s.joints[e].b);
  {
    std::map<std::pair<int, int>, int> pairs;
    for (const Joint& j : s.joints) ++pairs[{std::min(j.a, j.b), std::max(j.a, j.b)}];
    for (const auto& [pair, c] : pairs) out.double_left += c > 1 ? c - 1 : 0;
    std::vector<Joint> bad;
    std::vector<Joint> proper;
    finder(s.slices, proper, &bad);
    out.improper_left = static_cast<int>(bad.size());
  }
  out.structure = std::move(s);
  out.graph = std::move(graph);
  out.sink = std::move(sink);
  return out;
}

}  // namespace fabkit::joinery
