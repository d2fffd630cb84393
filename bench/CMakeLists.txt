find_package(benchmark REQUIRED)

# Google Benchmark micro-benchmarks; bench/run.sh runs them and writes rows of BENCHMARKS.md.
function(fabkit_add_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} fabkit_core_io benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE FABKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes")
endfunction()

fabkit_add_bench(bench_io bench_io.cpp fabkit_core_io)
fabkit_add_bench(bench_field bench_field.cpp fabkit_core_field)
fabkit_add_bench(bench_geodesic bench_geodesic.cpp fabkit_core_geometry)
fabkit_add_bench(bench_texture bench_texture.cpp fabkit_texture)
fabkit_add_bench(bench_linalg bench_linalg.cpp fabkit_core_base)
fabkit_add_bench(bench_joinery bench_joinery.cpp fabkit_joinery)
