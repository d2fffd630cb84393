// Heat-method geodesics: precompute (operators + two Cholesky factorizations) and per-query cost,
// on the bunny (bunny00.off, 75k faces) and on a procedural icosphere of similar size, which runs
// even without the data set. Run several times and compare base vs head in one session
// (STYLE.md); absolute times depend on the BLAS recorded in the context block.
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <string>

#include "core/geodesic.h"
#include "core/io/mesh_io.h"
#include "core/shapes.h"
#include "core/sparse.h"

namespace {

const bool kContextAdded = [] {
  benchmark::AddCustomContext("blas", fabkit::blas_description());
  return true;
}();

// Loads each model once per process. Returns nullptr (after reporting) if it cannot be read.
const fabkit::Mesh* model(benchmark::State& state, const std::string& name) {
  static std::map<std::string, fabkit::Mesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    try {
      fabkit::Mesh mesh = name == "icosphere6" ? fabkit::shapes::icosphere(6)
                                               : fabkit::read_mesh(FABKIT_DATA_DIR "/" + name + ".off");
      it = cache.emplace(name, std::move(mesh)).first;
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return nullptr;
    }
  }
  return &it->second;
}

void precompute(benchmark::State& state, const std::string& name) {
  const fabkit::Mesh* mesh = model(state, name);
  if (!mesh) return;
  for (auto _ : state) {
    fabkit::HeatGeodesicSolver solver(*mesh);
    benchmark::DoNotOptimize(solver.heat_time());
  }
  state.counters["faces"] = mesh->num_faces();
  state.counters["vertices"] = mesh->num_vertices();
}

void query(benchmark::State& state, const std::string& name) {
  const fabkit::Mesh* mesh = model(state, name);
  if (!mesh) return;
  const fabkit::HeatGeodesicSolver solver(*mesh);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> vertex(0, mesh->num_vertices() - 1);
  for (auto _ : state) {
    Eigen::VectorXd d = solver.distance(vertex(rng));
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["faces"] = mesh->num_faces();
}

BENCHMARK_CAPTURE(precompute, bunny00, std::string("bunny00"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(query, bunny00, std::string("bunny00"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(precompute, icosphere6, std::string("icosphere6"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(query, icosphere6, std::string("icosphere6"))->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
