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

# Not a benchmark: the step study of tests/texture/test_shape_derivative.cpp (BENCHMARKS.md).
add_executable(shape_derivative_study shape_derivative_study.cpp)
target_link_libraries(shape_derivative_study PRIVATE fabkit_texture)

# Not a benchmark: the lookup map's fits again from their sweep seeds (BENCHMARKS.md).
add_executable(texture_map_fits texture_map_fits.cpp)
target_link_libraries(texture_map_fits PRIVATE fabkit_texture)
