// The forces that drive a FlexMold piece off the object (thesis §4.2.1 "Extraction Path"): the
// detaching force along the distance field and the moving forces from geodesic isolines of the
// piece's border (Fig. 4.9, 4.10), with the cached closest-point queries they use.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/geodesic.h"
#include "core/operators.h"
#include "core/rigid_fit.h"
#include "core/union_find.h"
#include "flexmold/shell_sim_impl.h"

namespace fabkit::flexmold {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

namespace {

// Connected parts of a mesh (through shared vertices): part id per vertex, ids in order of first
// appearance.
std::vector<int> connected_parts(const Mesh& mesh, int& count) {
  const int n = mesh.num_vertices();
  UnionFind groups(n);
  for (const Tri& t : mesh.faces) {
    groups.unite(t[1], t[0]);
    groups.unite(t[2], t[0]);
  }
  std::vector<int> id_of_root(n, -1), part(n);
  count = 0;
  for (int i = 0; i < n; ++i) {
    int& id = id_of_root[groups.find(i)];
    if (id < 0) id = count++;
    part[i] = id;
  }
  return part;
}

}  // namespace

// Thesis §4.2.1 "Moving Forces" (Fig. 4.10), all at rest: the geodesic distance g from the border,
// per connected part the set V_k and its intensity ramp, the isolines and their point pairs.
void ExtractionSimulator::Impl::build_moving_forces() {
  const Topology topo = build_topology(rest);
  std::vector<int> border;
  std::vector<char> on_border(n, 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e)) on_border[topo.edges[e][0]] = on_border[topo.edges[e][1]] = 1;
  for (int i = 0; i < n; ++i)
    if (on_border[i]) border.push_back(i);
  if (border.empty())
    throw InputError("ExtractionSimulator: the patch has no border (a closed piece cannot be extracted)");
  int count = 0;
  part_of = connected_parts(rest, count);
  parts.assign(count, MovingPart{});

  const Eigen::VectorXd g = HeatGeodesicSolver(rest).distance(border);
  border_distance.assign(g.data(), g.data() + n);
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(g[i]))
      throw InputError(
          "ExtractionSimulator: a connected part of the patch has no border "
          "(a closed piece cannot be extracted)");
  choose_moving_vertices(g);
  pair_isolines(sample_isolines(topo, g, border));
}

// V_k: the moving_fraction of each part's vertices farthest from the border; intensity linear in g
// from 0 on the border of V_k (its smallest distance) to 1 on the farthest vertex.
void ExtractionSimulator::Impl::choose_moving_vertices(const Eigen::VectorXd& g) {
  std::vector<std::vector<int>> verts(parts.size());
  for (int i = 0; i < n; ++i) verts[part_of[i]].push_back(i);
  for (std::size_t pk = 0; pk < parts.size(); ++pk) {
    std::vector<int>& vs = verts[pk];
    std::sort(vs.begin(), vs.end(), [&](int a, int b) { return g[a] > g[b] || (g[a] == g[b] && a < b); });
    const double gmax = g[vs.front()];
    const int count = std::max(1, static_cast<int>(std::ceil(opt.moving_fraction * vs.size())));
    const double gthr = g[vs[count - 1]];
    MovingPart& part = parts[pk];
    for (int k = 0; k < count; ++k) {
      part.vertices.push_back(vs[k]);
      part.ramp.push_back(gmax > gthr ? (g[vs[k]] - gthr) / (gmax - gthr) : 1.0);
    }
    // Isolines every isoline_spacing·D (1/20 of the diagonal); a part too narrow for two gets them
    // gmax/2 apart (our choice: the thesis does not say what a small piece does).
    part.spacing = std::min(opt.isoline_spacing * diag, 0.5 * gmax);
  }
}

// Isoline points per part and level: l_0 = the border vertices, l_i (i ≥ 1) = the crossings of the
// level i·spacing with the mesh edges (on a uniformly remeshed patch these are regularly spaced, as
// the thesis asks). Each point keeps its rest position and the unit geodesic gradient there (mean
// over the faces of its edge or vertex).
ExtractionSimulator::Impl::Isolines ExtractionSimulator::Impl::sample_isolines(
    const Topology& topo, const Eigen::VectorXd& g, const std::vector<int>& border) {
  const Eigen::VectorXd grad = face_gradient(rest) * g;  // 3 rows per face
  auto face_grad = [&](int f) { return Vec3(grad[3 * f], grad[3 * f + 1], grad[3 * f + 2]); };
  Isolines lines(parts.size());
  auto add_point = [&](int pk, int level, const IsoPoint& ip, const Vec3& dir) {
    auto& l = lines[pk];
    if (static_cast<int>(l.size()) <= level) l.resize(level + 1);
    const Vec3 pos = (1.0 - ip.t) * rest.positions[ip.a] + ip.t * rest.positions[ip.b];
    const double dn = dir.norm();
    l[level].push_back({static_cast<int>(iso_points.size()), pos, dn > 0.0 ? Vec3(dir / dn) : Vec3::Zero()});
    iso_points.push_back(ip);
  };
  for (int b : border) {
    Vec3 dir = Vec3::Zero();
    for (int k = topo.vertex_face_offsets[b]; k < topo.vertex_face_offsets[b + 1]; ++k)
      dir += face_grad(topo.vertex_face_list[k]);
    add_point(part_of[b], 0, {b, b, 0.0}, dir);
  }
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.edges[e][0], b = topo.edges[e][1];
    const int pk = part_of[a];
    const double h = parts[pk].spacing;
    if (!(h > 0.0)) continue;
    const double ga = g[a], gb = g[b];
    const double lo = std::min(ga, gb), hi = std::max(ga, gb);
    Vec3 dir = Vec3::Zero();
    for (int k = topo.edge_face_offsets[e]; k < topo.edge_face_offsets[e + 1]; ++k)
      dir += face_grad(topo.edge_face_list[k]);
    // Levels ℓ = i·h, i ≥ 1, with lo < ℓ ≤ hi.
    for (int i = std::max(1, static_cast<int>(std::floor(lo / h)) + 1); i * h <= hi; ++i)
      if (i * h > lo) add_point(pk, i, {a, b, (i * h - ga) / (gb - ga)}, dir);
  }
  return lines;
}

// Pairs p_j^i → p_j^{i+1}: each point of l_i with the point of l_{i+1} nearest to
// p + spacing·∇g/|∇g| (our reading of "the corresponding point closest on l_{i+1} along the
// geodesic gradient direction", measured at rest; brute force, once per simulation).
void ExtractionSimulator::Impl::pair_isolines(const Isolines& lines) {
  for (std::size_t pk = 0; pk < parts.size(); ++pk) {
    const auto& l = lines[pk];
    for (std::size_t i = 0; i + 1 < l.size(); ++i) {
      if (l[i + 1].empty()) continue;
      for (const RestPoint& p : l[i]) {
        const Vec3 target = p.pos + parts[pk].spacing * p.dir;
        double best = kInf;
        int best_id = -1;
        for (const RestPoint& q : l[i + 1]) {
          const double d = (q.pos - target).squaredNorm();
          if (d < best) {
            best = d;
            best_id = q.id;
          }
        }
        parts[pk].pairs.emplace_back(p.id, best_id);
      }
    }
  }
}

// Closest-point query of vertex i at p, served from its cache when that is provably good enough.
// The distance is 1-Lipschitz, so after moving δ from a query at distance d the vertex is still
// outside at ≥ d − δ. Fresh query when (a) it may be within `near` (contact planes, inside test),
// or (b) it may feel the detaching force and moved more than half its distance (the force then
// uses the cached closest point: direction (p − c)/|p − c|, distance |p − c| ≥ the true one).
CastObject::Sample ExtractionSimulator::Impl::surface_at(int i, const Vec3& p, double near) {
  Probe& pr = probes[i];
  if (pr.valid) {
    const double moved = (p - pr.at).norm();
    if (moved <= 1e-12 * diag) return pr.sample;
    const double d = pr.sample.signed_distance;
    const double lower = d - moved;
    if (d > 0.0 && lower > near && lower > 0.0) {
      if (lower >= opt.detaching_range * diag) return {lower, pr.sample.closest, pr.sample.normal};
      if (moved <= 0.5 * d) {
        const Vec3 diff = p - pr.sample.closest;
        const double len = diff.norm();
        return {len, pr.sample.closest, diff / len};
      }
    }
  }
  pr.sample = pr.valid ? object->sample(p, pr.sample) : object->sample(p);
  pr.valid = true;
  pr.at = p;
  ++queries;
  return pr.sample;
}

ExternalForces ExtractionSimulator::Impl::compute_forces() {
  ExternalForces f;
  f.detaching.assign(n, Vec3::Zero());
  f.moving.assign(n, Vec3::Zero());
  // Detaching force (thesis §4.2.1, Fig. 4.9): away from the object along the distance gradient,
  // |F| = a_D·max(0, 1 − d/(D/3)). The thesis's "negative gradient of the distance field" points
  // away from the surface only for a distance that grows inwards; we use the outward direction,
  // which is what the text means ("pushes the mold piece away from the object surface").
  const double range = opt.detaching_range * diag, amax = opt.detaching_acceleration * diag;
  if (amax > 0.0) {
    for (int i = 0; i < n; ++i) {
      const CastObject::Sample s = surface_at(i, x.row(i).transpose(), 0.0);
      const double d = std::max(0.0, s.signed_distance);
      if (d < range) f.detaching[i] = amax * (1.0 - d / range) * s.normal;
    }
  }
  // Moving forces (thesis §4.2.1, Fig. 4.10): τ = the rigid transform best matching the tracked
  // point pairs p_j^i → p_j^{i+1}; on V_k the force has direction τ(v) − v and intensity growing
  // linearly with the border distance. A near-identity τ (a flat piece, whose isolines contract
  // in-plane) would give a direction of pure noise, so |τ(v) − v| below a tenth of the spacing
  // scales the force down instead of being normalized (our choice).
  const double mmax = opt.moving_acceleration * diag;
  if (mmax > 0.0) {
    std::vector<Vec3> src, dst;
    for (const MovingPart& part : parts) {
      if (part.pairs.empty()) continue;
      src.clear();
      dst.clear();
      for (const auto& [a, b] : part.pairs) {
        src.push_back(point(iso_points[a]));
        dst.push_back(point(iso_points[b]));
      }
      Eigen::Matrix3d rot;
      Vec3 trans;
      rigid_fit(src, dst, rot, trans);
      for (std::size_t k = 0; k < part.vertices.size(); ++k) {
        const int vi = part.vertices[k];
        const Vec3 p = x.row(vi).transpose();
        const Vec3 disp = rot * p + trans - p;
        f.moving[vi] = mmax * part.ramp[k] * disp / std::max(disp.norm(), 0.1 * part.spacing);
      }
    }
  }
  return f;
}

}  // namespace fabkit::flexmold
