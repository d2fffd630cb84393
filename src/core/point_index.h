// Merging points that coincide: the one spatial hash of fabkit for welding vertices (STL corners,
// tiled cells, rounded boolean results) and for identifying nodes (periodic cells, symmetry
// orbits).
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

//! Points in a spatial hash. With a tolerance tol > 0, two points are the same when they are
//! within tol in every coordinate (max-norm); with tol = 0, when their coordinates are equal
//! (−0 equals +0; an open-addressing table keyed on the bits, fast enough for STL corners).
class PointIndex {
 public:
  explicit PointIndex(double tol = 1e-9);  //!< InternalError for a negative or non-finite tol
  //! Room for `points` points without rehashing (tol = 0; a hint otherwise).
  void reserve(size_t points);
  //! Id of the first point added that is the same as p, adding p if there is none.
  int insert(const Vec3& p);
  //! Adds p as a point of its own, even if the same as one already there; returns its id.
  int add(const Vec3& p);
  //! Id of the first point the same as p, or −1.
  int find(const Vec3& p) const;
  //! Calls f(id) for every point the same as p (in no particular order). tol > 0 only.
  template <class F>
  void for_each_same(const Vec3& p, F&& f) const;
  const std::vector<Vec3>& points() const { return points_; }
  int size() const { return static_cast<int>(points_.size()); }

 private:
  using Key = std::array<long long, 3>;
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  Key key_of(const Vec3& p) const;
  static size_t exact_hash(const Vec3& p);
  void grow_exact();

  double tol_;
  double cell_;
  std::vector<Vec3> points_;
  std::unordered_map<Key, std::vector<int>, KeyHash> buckets_;  // tol > 0
  std::vector<int> slots_;                                      // tol = 0: open addressing
};

template <class F>
void PointIndex::for_each_same(const Vec3& p, F&& f) const {
  // Only the cells that the box p ± tol overlaps (usually one: the cell is 4·tol wide).
  const Key lo = key_of(p - Vec3::Constant(tol_)), hi = key_of(p + Vec3::Constant(tol_));
  for (long long i = lo[0]; i <= hi[0]; ++i)
    for (long long j = lo[1]; j <= hi[1]; ++j)
      for (long long k = lo[2]; k <= hi[2]; ++k) {
        const auto it = buckets_.find({i, j, k});
        if (it == buckets_.end()) continue;
        for (int id : it->second)
          if ((points_[id] - p).cwiseAbs().maxCoeff() <= tol_) f(id);
      }
}

//! Welds the vertices of `mesh` closer than `tolerance` (Euclidean) to each other, transitively
//! (a chain of close vertices becomes one), at the position of the lowest index; faces that
//! collapse are dropped, unreferenced vertices removed. `may_weld(v, w)`, when given, can keep
//! a pair apart.
template <class MayWeld>
void weld_vertices(Mesh& mesh, double tolerance, MayWeld&& may_weld);

}  // namespace fabkit

#include "core/union_find.h"

namespace fabkit {

template <class MayWeld>
void weld_vertices(Mesh& mesh, double tolerance, MayWeld&& may_weld) {
  const int nv = mesh.num_vertices();
  PointIndex index(tolerance);
  for (const Vec3& p : mesh.positions) index.add(p);
  UnionFind sets(nv);
  for (int v = 0; v < nv; ++v)
    index.for_each_same(mesh.positions[v], [&](int w) {
      if (w < v && (mesh.positions[w] - mesh.positions[v]).norm() <= tolerance && may_weld(v, w)) sets.unite(v, w);
    });
  std::vector<Tri> faces;
  for (Tri t : mesh.faces) {
    for (int& v : t) v = sets.find(v);
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) faces.push_back(t);
  }
  mesh.faces = std::move(faces);
  remove_unreferenced_vertices(mesh);
}

}  // namespace fabkit
