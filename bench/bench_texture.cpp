// The topology enumeration of thesis §5.3 (all 1 205 topologies; target 30 s) and periodic
// homogenization with quadratic tets on cubic-cross lattices of growing size (compared with the
// thesis's ~60k and ~126k linear tets, §5.4).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "texture/enumerate.h"
#include "texture/pattern_gradient.h"
#include "texture/tet_homogenize.h"

namespace {

fabkit::texture::TetMesh cross_lattice(int n, int w) {
  std::vector<std::uint8_t> solid(static_cast<std::size_t>(n) * n * n);
  const int lo = (n - w) / 2, hi = lo + w;
  auto in = [&](int a) { return a >= lo && a < hi; };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        solid[(static_cast<std::size_t>(k) * n + j) * n + i] = (in(i) + in(j) + in(k)) >= 2;
  return fabkit::texture::voxel_tet_mesh(solid, n, n, n, 5.0);
}

template <typename Solver>
void run_homogenization(benchmark::State& state, Solver solve) {
  const auto mesh = cross_lattice(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  fabkit::texture::TetHomogenizationResult r;
  for (auto _ : state) r = solve(mesh);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["tets"] = r.tets;
  state.counters["dofs"] = r.dofs;
  state.counters["setup_s"] = r.seconds_setup;
  state.counters["factor_s"] = r.seconds_factor;
  state.counters["solve_s"] = r.seconds_solve;
  state.counters["iterations"] = r.iterations;
  state.counters["peak_MiB"] = usage.ru_maxrss / 1024.0;
}

void homogenize(benchmark::State& state) {
  run_homogenization(state, [](const auto& m) { return fabkit::texture::homogenize_tets(m); });
}

// The same meshes (O_h-symmetric: a centred cross on the symmetric 24-tet split) through the
// octant solver (homogenize_cubic_cell), which must give the same C^H.
void homogenize_cubic(benchmark::State& state) {
  run_homogenization(state, [](const auto& m) { return fabkit::texture::homogenize_cubic_cell(m); });
}

}  // namespace

// The cubic runs first: peak memory (ru_maxrss) only grows within the process.
void enumerate(benchmark::State& state) {
  fabkit::texture::Enumeration e;
  for (auto _ : state) e = fabkit::texture::enumerate_topologies();
  state.counters["topologies"] = static_cast<double>(e.topologies.size());
}

// One gradient evaluation of the shape optimization (thesis §5.5: inflate, mesh, 6 cell problems,
// shape derivative; the thesis: 4.75 s on one Xeon core) at the automatic resolution: bcc with
// 1 mm bars, and the enumerated topology E1-E4 (2 offsets, 2 thicknesses) at 0.5 and 0.7 mm.
void gradient(benchmark::State& state) {
  using fabkit::texture::Pattern;
  const double t = state.range(1) / 10.0;
  const Pattern p = state.range(0) == 0 ? Pattern::from_topology({{0, 3}}, fabkit::texture::ThicknessOn::kNodes, t)
                                        : Pattern::from_topology({{5, 8}}, fabkit::texture::ThicknessOn::kNodes, t);
  fabkit::texture::PatternGradient g;
  for (auto _ : state) g = fabkit::texture::pattern_gradient(p);
  state.counters["resolution"] = g.resolution;
  state.counters["tets"] = g.tets;
  state.counters["parameters"] = static_cast<double>(g.dC.size());
  state.counters["mesh_s"] = g.seconds_mesh;
  state.counters["solve_s"] = g.seconds_solve;
  state.counters["derivative_s"] = g.seconds_derivative;
}

BENCHMARK(gradient)->Args({0, 10})->Args({1, 5})->Args({1, 7})->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(enumerate)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(homogenize_cubic)->Args({30, 6})->Args({36, 8})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(homogenize)->Args({30, 6})->Args({36, 7})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
