// Disjoint sets over 0..n−1 (union by smaller index, path halving): the smaller root survives,
// so a set is named by its smallest member.
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

namespace fabkit {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  //! Joins the sets of a and b; returns the surviving root (the smaller).
  int unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
    return std::min(a, b);
  }
};

}  // namespace fabkit
