// Cross-field pipeline on bunny00 (75k faces, a real scan). Budget: the full field (curvature,
// solve, singularities) <= 3 s. Links fabkit_core_field, fabkit_core_io, benchmark::benchmark.
#include <benchmark/benchmark.h>

#include <string>

#include "core/field/cross_field.h"
#include "core/field/curvature.h"
#include "core/io/mesh_io.h"
#include "core/sparse.h"

namespace {

using namespace fabkit;

const Mesh& bunny() {
  static const Mesh mesh = read_mesh(std::string(FABKIT_DATA_DIR) + "/bunny00.off");
  return mesh;
}

const Topology& bunny_topology() {
  static const Topology topo = build_topology(bunny());
  return topo;
}

void set_counters(benchmark::State& state) {
  state.counters["faces"] = bunny().num_faces();
  state.SetLabel(blas_description());
}

void BM_FaceCurvature(benchmark::State& state) {
  const Mesh& m = bunny();
  const Topology& topo = bunny_topology();
  for (auto _ : state) benchmark::DoNotOptimize(face_principal_curvatures(m, topo));
  set_counters(state);
}
BENCHMARK(BM_FaceCurvature)->Unit(benchmark::kMillisecond);

// What a pipeline pays: topology, curvature, the CHOLMOD factor and solve, singularities.
void BM_CrossFieldFull(benchmark::State& state) {
  const Mesh& m = bunny();
  CrossFieldOptions options;
  options.alignment_weight = static_cast<double>(state.range(0)) / 100.0;
  std::size_t singularities = 0;
  for (auto _ : state) {
    const CrossField field = compute_cross_field(m, options);
    singularities = field.singularities.size();
    benchmark::DoNotOptimize(field.directions.data());
  }
  set_counters(state);
  state.counters["alignment_weight"] = options.alignment_weight;
  state.counters["singularities"] = static_cast<double>(singularities);
}
// 10 = the default weight 0.1; 0 = smoothness only (inverse power iteration, the slow path).
BENCHMARK(BM_CrossFieldFull)->Arg(10)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_Singularities(benchmark::State& state) {
  const Mesh& m = bunny();
  const Topology& topo = bunny_topology();
  const CrossField field = compute_cross_field(m, topo);
  for (auto _ : state)
    benchmark::DoNotOptimize(cross_field_singularities(m, topo, field.directions));
  set_counters(state);
}
BENCHMARK(BM_Singularities)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
