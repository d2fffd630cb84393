// A triangle by its three vertex ids in any order: the key that finds the faces occurring twice
// (the inner faces of a tet mesh, the faces that two tiled cells share).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "core/mesh.h"

namespace fabkit::texture {

struct FaceKey {
  std::array<std::uint64_t, 3> ids;  //!< sorted
  bool operator==(const FaceKey& o) const { return ids == o.ids; }
  static FaceKey of(const Tri& f) {
    std::array<int, 3> s{f[0], f[1], f[2]};
    std::sort(s.begin(), s.end());
    return {{static_cast<std::uint64_t>(s[0]), static_cast<std::uint64_t>(s[1]), static_cast<std::uint64_t>(s[2])}};
  }
};

struct FaceKeyHash {
  size_t operator()(const FaceKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint64_t b : k.ids) h = (h ^ b) * 1099511628211ull ^ (b >> 29);
    return static_cast<size_t>(h);
  }
};

}  // namespace fabkit::texture
