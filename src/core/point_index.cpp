#include "core/point_index.h"

#include <bit>
#include <cmath>

#include "core/error.h"

namespace fabkit {

PointIndex::PointIndex(double tol) : tol_(tol), cell_(4.0 * tol) {
  FABKIT_ASSERT(tol >= 0.0 && std::isfinite(tol), "PointIndex needs a finite tolerance >= 0");
  if (tol_ == 0.0) slots_.assign(1024, -1);
}

size_t PointIndex::KeyHash::operator()(const Key& k) const {
  size_t h = 1469598103934665603ull;
  for (long long v : k) h = (h ^ static_cast<size_t>(v)) * 1099511628211ull;
  return h;
}

PointIndex::Key PointIndex::key_of(const Vec3& p) const {
  return {static_cast<long long>(std::floor(p.x() / cell_)), static_cast<long long>(std::floor(p.y() / cell_)),
          static_cast<long long>(std::floor(p.z() / cell_))};
}

size_t PointIndex::exact_hash(const Vec3& p) {
  // Float-derived doubles have 29 zero low mantissa bits, so the bits need a full avalanche
  // (murmur3's fmix64) before the table mask takes the low ones.
  std::uint64_t h = std::bit_cast<std::uint64_t>(p.x());
  h = h * 0x9e3779b97f4a7c15ULL ^ std::bit_cast<std::uint64_t>(p.y());
  h = h * 0x9e3779b97f4a7c15ULL ^ std::bit_cast<std::uint64_t>(p.z());
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return static_cast<size_t>(h);
}

void PointIndex::grow_exact() {
  std::vector<int> old(slots_.size() * 2, -1);
  old.swap(slots_);
  const size_t mask = slots_.size() - 1;
  for (int v = 0; v < size(); ++v) {
    size_t i = exact_hash(points_[v]) & mask;
    while (slots_[i] >= 0) i = (i + 1) & mask;
    slots_[i] = v;
  }
}

void PointIndex::reserve(size_t points) {
  points_.reserve(points);
  if (tol_ != 0.0) return;
  size_t capacity = slots_.size();
  while (capacity < points * 3) capacity *= 2;
  if (capacity > slots_.size()) {
    slots_.assign(capacity, -1);
    const size_t mask = slots_.size() - 1;
    for (int v = 0; v < size(); ++v) {
      size_t i = exact_hash(points_[v]) & mask;
      while (slots_[i] >= 0) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }
}

int PointIndex::find(const Vec3& q) const {
  if (tol_ == 0.0) {
    const Vec3 p = q + Vec3::Zero();  // -0.0 + 0.0 == +0.0: both zeros are one
    const size_t mask = slots_.size() - 1;
    for (size_t i = exact_hash(p) & mask;; i = (i + 1) & mask) {
      const int v = slots_[i];
      if (v < 0) return -1;
      const Vec3& r = points_[v];
      if (r.x() == p.x() && r.y() == p.y() && r.z() == p.z()) return v;
    }
  }
  int best = -1;
  for_each_same(q, [&best](int id) {
    if (best < 0 || id < best) best = id;
  });
  return best;
}

int PointIndex::add(const Vec3& q) {
  const Vec3 p = tol_ == 0.0 ? Vec3(q + Vec3::Zero()) : q;
  points_.push_back(p);
  const int id = size() - 1;
  if (tol_ == 0.0) {
    if (points_.size() * 2 >= slots_.size()) {
      grow_exact();  // re-inserts every point, this one included
      return id;
    }
    const size_t mask = slots_.size() - 1;
    size_t i = exact_hash(p) & mask;
    while (slots_[i] >= 0) i = (i + 1) & mask;
    slots_[i] = id;
  } else {
    buckets_[key_of(p)].push_back(id);
  }
  return id;
}

int PointIndex::insert(const Vec3& p) {
  const int found = find(p);
  return found >= 0 ? found : add(p);
}

}  // namespace fabkit
