// Casting orientation and air vents, thesis §4.3.1 (see vents.h).
#include "flexmold/vents.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <queue>
#include <string>

#include "core/error.h"
#include "core/union_find.h"

namespace fabkit::flexmold {

HeightAnalysis::HeightAnalysis(const Mesh& mesh) : mesh_(mesh) {
  const int n = mesh.num_vertices();
  std::vector<std::vector<int>> ring(n);
  area_.assign(n, 0.0);
  normal_.assign(n, Vec3::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    const double a = face_area(mesh, f) / 3.0;
    const Vec3 weighted = a * face_normal(mesh, f);
    for (int k = 0; k < 3; ++k) {
      area_[t[k]] += a;
      normal_[t[k]] += weighted;
      if (t[k] == t[(k + 1) % 3]) continue;
      ring[t[k]].push_back(t[(k + 1) % 3]);
      ring[t[(k + 1) % 3]].push_back(t[k]);
    }
  }
  offsets_.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) {
    std::sort(ring[v].begin(), ring[v].end());
    ring[v].erase(std::unique(ring[v].begin(), ring[v].end()), ring[v].end());
    offsets_[v + 1] = offsets_[v] + static_cast<int>(ring[v].size());
  }
  neighbors_.reserve(offsets_[n]);
  for (const auto& r : ring) neighbors_.insert(neighbors_.end(), r.begin(), r.end());
  tie_ = 1e-9 * bounding_box(mesh).diagonal();
}

std::vector<HeightMaximum> HeightAnalysis::maxima(const Vec3& up) const {
  const double len = up.norm();
  if (!(len > 0)) throw InputError("height maxima: the up direction is zero");
  const Vec3 u = up / len;
  const int n = mesh_.num_vertices();
  std::vector<double> h(n);
  for (int v = 0; v < n; ++v) h[v] = u.dot(mesh_.positions[v]);

  // Plateaus: vertices joined by edges of equal height (a box's top face is one maximum).
  UnionFind plateaus(n);
  for (int v = 0; v < n; ++v)
    for (int k = offsets_[v]; k < offsets_[v + 1]; ++k) {
      const int w = neighbors_[k];
      if (w > v && std::abs(h[w] - h[v]) <= tie_) plateaus.unite(v, w);
    }
  std::vector<char> is_max(n, 1);
  for (int v = 0; v < n; ++v) {
    if (offsets_[v] == offsets_[v + 1]) {
      is_max[plateaus.find(v)] = 0;  // unreferenced vertex
      continue;
    }
    for (int k = offsets_[v]; k < offsets_[v + 1]; ++k)
      if (h[neighbors_[k]] > h[v] + tie_) is_max[plateaus.find(v)] = 0;
  }
  // Only ceilings trap the cast's air: where the object lies below the maximum (outward normal
  // up). The top of an overhang's underside (object above, outward normal down) is a maximum of
  // the space outside the object, filled by the mold, not by resin.
  std::vector<double> lift(n, 0.0);
  for (int v = 0; v < n; ++v)
    if (is_max[plateaus.find(v)]) lift[plateaus.find(v)] += u.dot(normal_[v]);
  for (int v = 0; v < n; ++v)
    if (plateaus.find(v) == v && lift[v] <= 0) is_max[v] = 0;
  std::vector<int> index_of_root(n, -1);
  std::vector<HeightMaximum> result;
  for (int v = 0; v < n; ++v) {
    const int r = plateaus.find(v);
    if (!is_max[r]) continue;
    if (index_of_root[r] < 0) {
      index_of_root[r] = static_cast<int>(result.size());
      result.emplace_back();
      result.back().height = h[v];
    }
    HeightMaximum& m = result[index_of_root[r]];
    m.region.push_back(v);
    m.height = std::max(m.height, h[v]);
  }
  for (HeightMaximum& m : result) {
    Vec3 centroid = Vec3::Zero();
    for (int v : m.region) centroid += mesh_.positions[v];
    centroid /= static_cast<double>(m.region.size());
    double best = std::numeric_limits<double>::infinity();
    for (int v : m.region) {
      const double d = (mesh_.positions[v] - centroid).squaredNorm();
      if (d < best) best = d, m.vertex = v;
    }
  }
  std::sort(result.begin(), result.end(), [](const HeightMaximum& a, const HeightMaximum& b) {
    return a.height != b.height ? a.height > b.height : a.vertex < b.vertex;
  });
  return result;
}

namespace {

// The one-ring graph of HeightAnalysis, for the helpers below.
struct Graph {
  const std::vector<int>& offsets;
  const std::vector<int>& neighbors;
  const std::vector<Vec3>& positions;
  bool isolated(int v) const { return offsets[v] == offsets[v + 1]; }
};

// Per vertex, the number of maxima in its connected component.
std::vector<int> maxima_in_component(const Graph& g, const std::vector<HeightMaximum>& maxima) {
  const int n = static_cast<int>(g.positions.size());
  std::vector<int> component(n, -1), count;
  std::vector<int> stack;
  for (int v = 0; v < n; ++v) {
    if (component[v] >= 0 || g.isolated(v)) continue;
    component[v] = static_cast<int>(count.size());
    count.push_back(0);
    stack.assign(1, v);
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (int k = g.offsets[x]; k < g.offsets[x + 1]; ++k)
        if (component[g.neighbors[k]] < 0)
          component[g.neighbors[k]] = component[v], stack.push_back(g.neighbors[k]);
    }
  }
  for (const HeightMaximum& m : maxima) ++count[component[m.vertex]];
  std::vector<int> result(n, 0);
  for (int v = 0; v < n; ++v)
    if (component[v] >= 0) result[v] = count[component[v]];
  return result;
}

// Per vertex (`words` 64-bit words each), the maxima in its shaking region S_v (§4.3.1, Fig.
// 4.15), grown by a breadth-first search from v through the vertices above v's downward cone of
// half-angle π/2 − α: up·(x − v) ≥ −sin α·|x − v| (squared: no square root in the inner loop).
// Plain searches cost O(V²) (minutes at 75k faces); two shortcuts bring that to seconds:
//  - if u ∈ S_v lies above v's *upward* cone, up·(u − v) ≥ sin α·|u − v|, then S_u ⊆ S_v (any x
//    above u's downward cone is above v's: up·(x − v) ≥ −sin α|x − u| + sin α|u − v| ≥
//    −sin α|x − v|), so v inherits every maximum of S_u — vertices are processed from the highest
//    down (`order`), so those are known — and the search does not go on through u. What lies
//    beyond u in S_v \ S_u is not searched: the regions are subsets of the thesis's S_v, which on
//    some shapes keeps a vent more than needed, or skips a vertex whose only maxima lie there;
//  - the search stops once every maximum of v's connected component has been found.
std::vector<std::uint64_t> shaking_regions(const Graph& g, const std::vector<double>& h,
                                           const std::vector<int>& max_of,
                                           const std::vector<int>& goal,
                                           const std::vector<int>& order, int words, double sin2,
                                           double tie) {
  const int n = static_cast<int>(g.positions.size());
  std::vector<std::uint64_t> found(static_cast<std::size_t>(n) * words, 0);
  auto set_of = [&](int v) { return found.data() + static_cast<std::size_t>(v) * words; };
  std::vector<char> done(n, 0);
  std::vector<int> seen(n, -1), queue;
  queue.reserve(n);
  for (const int v : order) {
    std::uint64_t* mine = set_of(v);
    int count = 0;
    auto merge = [&](const std::uint64_t* theirs) {
      for (int w = 0; w < words; ++w) {
        const std::uint64_t fresh = theirs[w] & ~mine[w];
        if (fresh) mine[w] |= fresh, count += std::popcount(fresh);
      }
    };
    const Vec3 pv = g.positions[v];
    const double hv = h[v] - tie;
    queue.assign(1, v);
    seen[v] = v;
    for (std::size_t q = 0; q < queue.size() && count < goal[v]; ++q) {
      const int x = queue[q];
      if (const int m = max_of[x]; m >= 0 && !(mine[m >> 6] >> (m & 63) & 1))
        mine[m >> 6] |= std::uint64_t{1} << (m & 63), ++count;
      if (x != v && done[x]) {
        const double rise = h[x] - h[v];
        if (rise > 0 && rise * rise >= sin2 * (g.positions[x] - pv).squaredNorm()) {
          merge(set_of(x));
          continue;
        }
      }
      for (int k = g.offsets[x]; k < g.offsets[x + 1]; ++k) {
        const int y = g.neighbors[k];
        if (seen[y] == v) continue;
        const double drop = hv - h[y];
        if (drop > 0 && drop * drop > sin2 * (g.positions[y] - pv).squaredNorm()) continue;
        seen[y] = v;
        queue.push_back(y);
      }
    }
    done[v] = 1;
  }
  return found;
}

// Greedy minimum set cover, lazily re-evaluated (an uncovered weight can only decrease): "we
// iteratively add one maxima at a time, favoring the ones that cover the larger uncovered portion
// of the surface, until the entire mesh is covered" (§4.3.1). A tiny per-vertex term keeps
// zero-area vertices counted. Ties go to the higher maximum (lower index).
std::vector<int> greedy_cover(const std::vector<std::vector<int>>& cover,
                              const std::vector<double>& area, int elements) {
  double mean_area = 0;
  for (double a : area) mean_area += a;
  mean_area /= std::max(1, elements);
  const double floor = 1e-9 * mean_area + 1e-300;
  std::vector<char> covered(area.size(), 0);
  auto weight = [&](int m) {
    double w = 0;
    for (int v : cover[m])
      if (!covered[v]) w += area[v] + floor;
    return w;
  };
  using Entry = std::pair<double, int>;  // (weight, −index)
  std::priority_queue<Entry> heap;
  for (int m = 0; m < static_cast<int>(cover.size()); ++m) heap.push({weight(m), -m});
  std::vector<int> chosen;
  int left = elements;
  while (left > 0 && !heap.empty()) {
    const Entry top = heap.top();
    heap.pop();
    const Entry now{weight(-top.second), top.second};
    if (now.first <= 0) continue;
    if (!heap.empty() && now < heap.top()) {
      heap.push(now);
      continue;
    }
    chosen.push_back(-now.second);
    for (int v : cover[-now.second])
      if (!covered[v]) covered[v] = 1, --left;
  }
  FABKIT_ASSERT(left == 0, "shaking cover left vertices uncovered");
  return chosen;
}

}  // namespace

std::vector<int> HeightAnalysis::shaking_cover(const Vec3& up,
                                               const std::vector<HeightMaximum>& maxima,
                                               double alpha_rad) const {
  if (!(alpha_rad >= 0 && alpha_rad < std::numbers::pi / 2))
    throw InputError("shaking cover: the shaking angle must be in [0°, 90°)");
  const double len = up.norm();
  if (!(len > 0)) throw InputError("shaking cover: the up direction is zero");
  const Vec3 u = up / len;
  const int n = mesh_.num_vertices();
  const int m_count = static_cast<int>(maxima.size());
  const Graph graph{offsets_, neighbors_, mesh_.positions};
  std::vector<int> max_of(n, -1);
  for (int m = 0; m < m_count; ++m)
    for (int v : maxima[m].region) max_of[v] = m;
  std::vector<double> h(n);
  for (int v = 0; v < n; ++v) h[v] = u.dot(mesh_.positions[v]);
  std::vector<int> order;
  for (int v = 0; v < n; ++v)
    if (!graph.isolated(v)) order.push_back(v);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return h[a] != h[b] ? h[a] > h[b] : a < b; });

  const int words = (m_count + 63) / 64;
  const double sin_a = std::sin(alpha_rad);
  const std::vector<std::uint64_t> found =
      shaking_regions(graph, h, max_of, maxima_in_component(graph, maxima), order, words,
                      sin_a * sin_a, tie_);
  // The elements to cover: the vertices with a maximum in their region. The others (on the
  // underside of an overhang, below a maximum that is no ceiling) shed their air into the volume
  // above them rather than along the surface.
  std::vector<std::vector<int>> cover(m_count);
  int elements = 0;
  for (const int v : order) {
    bool any = false;
    for (int w = 0; w < words; ++w)
      for (std::uint64_t bits = found[static_cast<std::size_t>(v) * words + w]; bits; bits &= bits - 1)
        cover[64 * w + std::countr_zero(bits)].push_back(v), any = true;
    elements += any;
  }
  return greedy_cover(cover, area_, elements);
}

std::vector<Vec3> sphere_directions(int n) {
  if (n < 1) throw InputError("sphere directions: need at least one direction");
  std::vector<Vec3> dirs;
  dirs.reserve(n);
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

Eigen::Matrix3d rotation_to_z(const Vec3& up) {
  const Vec3 u = up.normalized();
  if (u.z() < -1 + 1e-12) return Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  return Eigen::Quaterniond::FromTwoVectors(u, Vec3::UnitZ()).toRotationMatrix();
}

VentPlan plan_vents(const Mesh& object, const VentOptions& options) {
  if (object.empty()) throw InputError("air vents: the object has no faces");
  if (options.directions < 1)
    throw InputError("air vents: need at least one casting direction, got " +
                     std::to_string(options.directions));
  if (!(options.shaking_angle_deg >= 0 && options.shaking_angle_deg < 90))
    throw InputError("air vents: the shaking angle must be in [0°, 90°)");
  if (options.up && !(options.up->norm() > 0 && options.up->allFinite()))
    throw InputError("air vents: the given casting direction is zero or not finite");
  const HeightAnalysis analysis(object);
  VentPlan plan;
  plan.directions = options.up ? std::vector<Vec3>{options.up->normalized()}
                               : sphere_directions(options.directions);
  plan.maxima_count.reserve(plan.directions.size());
  for (std::size_t i = 0; i < plan.directions.size(); ++i) {
    const int count = static_cast<int>(analysis.maxima(plan.directions[i]).size());
    plan.maxima_count.push_back(count);
    // "pick the one that minimizes the number of required air vents" (§4.3.1, [KISS15]).
    if (plan.direction < 0 || count < plan.maxima_count[plan.direction] ||
        (count == plan.maxima_count[plan.direction] &&
         plan.directions[i].z() > plan.directions[plan.direction].z()))
      plan.direction = static_cast<int>(i);
  }
  plan.up = plan.directions[plan.direction];
  plan.maxima = analysis.maxima(plan.up);
  plan.vents = analysis.shaking_cover(plan.up, plan.maxima,
                                      options.shaking_angle_deg * std::numbers::pi / 180.0);
  // Maxima are sorted highest first, so the smallest kept index is the highest: resin poured
  // there fills the cavity up to its top.
  if (!plan.vents.empty()) plan.pour = *std::min_element(plan.vents.begin(), plan.vents.end());
  return plan;
}

}  // namespace fabkit::flexmold
