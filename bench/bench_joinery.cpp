// Joinery micro-benchmarks: the sink-set search of thesis §3.5.1, 100k random
// maximal independent sets on a 120-slice graph (target ≤ 0.3 s).
#include <benchmark/benchmark.h>

#include <random>

#include "joinery/slice_graph.h"

namespace {

std::vector<fabkit::joinery::GraphEdge> random_graph(int n, int m) {
  std::mt19937_64 rng(11);
  std::vector<fabkit::joinery::GraphEdge> edges;
  while (static_cast<int>(edges.size()) < m) {
    const int a = static_cast<int>(rng() % n), b = static_cast<int>(rng() % n);
    if (a != b) edges.push_back({a, b, fabkit::Vec3::UnitZ()});
  }
  return edges;
}

void sink_set(benchmark::State& state) {
  const auto edges = random_graph(120, 400);
  fabkit::joinery::SinkSetOptions o;
  o.tries = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(fabkit::joinery::find_sink_set(120, edges, o));
}

}  // namespace

BENCHMARK(sink_set)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
