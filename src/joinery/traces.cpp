#include "joinery/traces.h"

#include <algorithm>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

// The arm of the cross at face f closest to direction d.
Vec3 closest_arm(const Vec3& u, const Vec3& n, const Vec3& d) {
  const Vec3 w = n.cross(u);
  const Vec3 arms[4] = {u, -u, w, -w};
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (arms[k].dot(d) > arms[best].dot(d)) best = k;
  return arms[best];
}

// Least-squares plane through a fixed point s (the start point: thesis §3.4.1, "constrained to
// lie on the initial face"), refitted as separatrix points arrive: the normal is the eigenvector of
// the smallest eigenvalue of Σ (q − s)(q − s)ᵀ. Until the points span a plane it is the initial
// normal (start direction × face normal), or the line's direction × face normal once they span a
// line.
class PlaneFit {
 public:
  PlaneFit(const Vec3& s, const Vec3& initial_normal, const Vec3& face_normal)
      : s_(s), normal_(initial_normal.normalized()), face_normal_(face_normal) {}

  //! Adds q if every point, q included, stays within tol of the refitted plane.
  bool try_add(const Vec3& q, double tol) {
    const Vec3 r = q - s_;
    const Eigen::Matrix3d m = scatter_ + r * r.transpose();
    Vec3 normal = normal_;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
    const Eigen::Vector3d ev = eig.eigenvalues();
    if (ev[2] > 0 && ev[1] > 1e-10 * ev[2]) {
      normal = eig.eigenvectors().col(0);
    } else if (ev[2] > 0) {
      const Vec3 line = eig.eigenvectors().col(2);
      const Vec3 c = line.cross(face_normal_);
      if (c.norm() > 1e-9) normal = c.normalized();
    }
    for (const Vec3& p : points_)
      if (std::abs((p - s_).dot(normal)) > tol) return false;
    if (std::abs(r.dot(normal)) > tol) return false;
    scatter_ = m;
    normal_ = normal;
    points_.push_back(q);
    return true;
  }
  const Vec3& normal() const { return normal_; }

 private:
  Vec3 s_, normal_, face_normal_;
  Eigen::Matrix3d scatter_ = Eigen::Matrix3d::Zero();
  std::vector<Vec3> points_;
};

struct Walk {
  std::vector<int> faces;  // crossed, start face first
  Vec3 end;                // last point within the plane tolerance
  int end_face = -1;
  bool returned = false;   // came back into the start face
  double length = 0.0;     // of the streamline, up to `end`
};

// Follows the streamline from p in face f along d until it leaves the plane, a boundary or the
// face budget, or re-enters the start face.
Walk walk(const Mesh& mesh, const Topology& topo, const std::vector<Vec3>& field, int f, Vec3 p, Vec3 d,
          PlaneFit& plane, const TraceOptions& options) {
  Walk w;
  w.faces.push_back(f);
  w.end = p;
  w.end_face = f;
  const int start = f;
  for (int step = 0; step < options.max_faces; ++step) {
    // Exit of the ray p + t d through the face's edges (the one hit first ahead).
    const Tri& tri = mesh.faces[f];
    double best_t = 1e300;
    int exit_k = -1;
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = mesh.positions[tri[k]];
      const Vec3& b = mesh.positions[tri[(k + 1) % 3]];
      // Solve p + t d = a + s (b − a) in the face plane (least squares in 3D, both tangent).
      const Vec3 e = b - a;
      const Vec3 nrm = d.cross(e);
      const double denom = nrm.squaredNorm();
      if (denom < 1e-24) continue;
      const double t = (a - p).cross(e).dot(nrm) / denom;
      const double s = (a - p).cross(d).dot(nrm) / denom;
      if (t > 1e-12 && s >= -1e-9 && s <= 1 + 1e-9 && t < best_t) {
        best_t = t;
        exit_k = k;
      }
    }
    if (exit_k < 0) break;
    const Vec3 q = p + best_t * d;
    if (!plane.try_add(q, options.max_plane_distance_mm)) break;
    w.length += (q - p).norm();
    w.end = q;
    w.end_face = f;
    // The face across the exit edge.
    const int va = tri[exit_k], vb = tri[(exit_k + 1) % 3];
    int g = -1;
    for (int k = 0; k < 3; ++k) {
      const auto& ed = topo.edges[topo.face_edges[f][k]];
      if ((ed[0] == va && ed[1] == vb) || (ed[0] == vb && ed[1] == va)) g = topo.neighbor(f, k);
    }
    if (g < 0) break;
    if (g == start) {
      w.returned = true;
      break;
    }
    // Unfold d across the edge: keep its component along the edge, turn the rest into g's plane,
    // pointing away from the edge.
    const Vec3 e = (mesh.positions[vb] - mesh.positions[va]).normalized();
    const Vec3 ng = face_normal(mesh, g);
    const double along = d.dot(e);
    Vec3 away = ng.cross(e);
    const Tri& tg = mesh.faces[g];
    const Vec3 cg = (mesh.positions[tg[0]] + mesh.positions[tg[1]] + mesh.positions[tg[2]]) / 3.0;
    if (away.dot(cg - q) < 0) away = -away;
    const Vec3 moved = along * e + std::sqrt(std::max(0.0, 1.0 - along * along)) * away;
    d = closest_arm(field[g], ng, moved).normalized();
    p = q;
    f = g;
    w.faces.push_back(f);
  }
  return w;
}

// Index of the point of `loop` nearest to p.
int nearest_index(const Polyline3& loop, const Vec3& p) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(loop.points.size()); ++i)
    if ((loop.points[i] - p).squaredNorm() < (loop.points[best] - p).squaredNorm()) best = i;
  return best;
}

}  // namespace

Trace trace_from_face(const Mesh& mesh, const Topology& topology, const std::vector<Vec3>& directions, int face,
                      int arm, const TraceOptions& options) {
  if (face < 0 || face >= mesh.num_faces()) throw InputError("trace: face " + std::to_string(face) + " out of range");
  if (arm != 0 && arm != 1) throw InputError("trace: arm must be 0 or 1");
  if (directions.size() != mesh.faces.size()) throw InputError("trace: the field has the wrong number of faces");
  Trace trace;
  trace.start_face = face;
  const Tri& tri = mesh.faces[face];
  trace.start_point = (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
  const Vec3 n = face_normal(mesh, face);
  const Vec3 u = directions[face].normalized();
  trace.direction = arm == 0 ? u : n.cross(u).normalized();
  // Separatrix both ways from the start, with the plane refitted through the start point
  // (thesis §3.4.1); it starts as the plane of the direction and the face normal.
  PlaneFit fit(trace.start_point, trace.direction.cross(n), n);
  const Walk forward = walk(mesh, topology, directions, face, trace.start_point, trace.direction, fit, options);
  Walk backward;
  if (!forward.returned)
    backward = walk(mesh, topology, directions, face, trace.start_point, -trace.direction, fit, options);
  trace.plane = SlicePlane::through(trace.start_point, fit.normal());

  // The section loop through the start face.
  const auto loops = slice_plane(mesh, topology, trace.plane.origin, trace.plane.normal());
  const Polyline3* loop = nullptr;
  int at = -1;
  for (const Polyline3& l : loops) {
    const auto it = std::find(l.faces.begin(), l.faces.end(), face);
    if (it != l.faces.end()) {
      loop = &l;
      at = static_cast<int>(it - l.faces.begin());
      break;
    }
  }
  if (!loop) return trace;  // the plane grazes the face: no trace
  if (forward.returned && loop->closed) {
    trace.curve = *loop;
    trace.closed = true;
  } else {
    // The arc of the loop from the backward end to the forward end through the start.
    const int n_pts = static_cast<int>(loop->points.size());
    const Vec3 tangent = loop->points[(at + 1) % n_pts] - loop->points[at];
    const bool along = tangent.dot(trace.direction) >= 0;
    const int i_fwd = nearest_index(*loop, forward.end);
    const int i_bwd = nearest_index(*loop, backward.faces.empty() ? trace.start_point : backward.end);
    const int step = along ? 1 : -1;
    const auto wrap = [&](int i) { return ((i % n_pts) + n_pts) % n_pts; };
    // Walk from the start towards each end (only as far as the loop goes when open), and never
    // much farther along the loop than the streamline went: the plane arc and the streamline stay
    // within the plane tolerance of each other, so their lengths are close.
    std::vector<Vec3> ahead, behind;
    const double slack = 4.0 * options.max_plane_distance_mm;
    const auto collect = [&](int first, int dir, int target, double budget, std::vector<Vec3>& out) {
      Vec3 last = trace.start_point;
      double run = 0.0;
      for (int i = first, c = 0; c < n_pts; ++c, i += dir) {
        if (!loop->closed && (i < 0 || i >= n_pts)) break;
        const Vec3& q = loop->points[wrap(i)];
        run += (q - last).norm();
        if (run > budget) break;
        out.push_back(q);
        last = q;
        if (wrap(i) == target) break;
      }
    };
    collect(at + (along ? 1 : 0), step, i_fwd, 1.5 * forward.length + slack, ahead);
    collect(at + (along ? 0 : 1), -step, i_bwd, 1.5 * backward.length + slack, behind);
    std::reverse(behind.begin(), behind.end());
    trace.curve.points = behind;
    trace.curve.points.push_back(trace.start_point);
    trace.curve.points.insert(trace.curve.points.end(), ahead.begin(), ahead.end());
    trace.curve.closed = false;
  }
  trace.length = polyline_length(trace.curve);
  return trace;
}

}  // namespace fabkit::joinery
