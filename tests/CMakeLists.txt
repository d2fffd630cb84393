find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so a change rebuilds little and ctest runs them in parallel.
# Labels: "fast" (default suite, also under sanitizers) or "slow" (ctest -L slow).
# Each test links only the core parts it needs (plus fabkit_core_io for loading models).
function(fabkit_add_test name source label)
  add_executable(${name} ${source} testing.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} fabkit_core_io GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FABKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes"
    FABKIT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FABKIT_BINARY="$<TARGET_FILE:fabkit>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

fabkit_add_test(test_mesh core/test_mesh.cpp fast fabkit_core_base)
fabkit_add_test(test_sparse core/test_sparse.cpp fast fabkit_core_base)
fabkit_add_test(test_io core/test_io.cpp fast fabkit_core_io)
fabkit_add_test(test_validate core/test_validate.cpp fast fabkit_core_repair)
fabkit_add_test(test_repair core/test_repair.cpp fast fabkit_core_repair)
fabkit_add_test(test_field core/test_field.cpp fast fabkit_core_field)
fabkit_add_test(test_geodesic core/test_geodesic.cpp fast fabkit_core_geometry)
fabkit_add_test(test_spatial core/test_spatial.cpp fast fabkit_core_geometry)
fabkit_add_test(test_polygon2 core/test_polygon2.cpp fast fabkit_core_geometry)
fabkit_add_test(test_cli apps/test_cli.cpp fast fabkit_core_base)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli fabkit)

fabkit_add_test(test_enumerate texture/test_enumerate.cpp fast fabkit_texture)
fabkit_add_test(test_pattern texture/test_pattern.cpp fast fabkit_texture)
fabkit_add_test(test_elasticity texture/test_elasticity.cpp fast fabkit_texture)
fabkit_add_test(test_voxel_homogenize texture/test_voxel_homogenize.cpp fast fabkit_texture)
fabkit_add_test(test_tet_homogenize texture/test_tet_homogenize.cpp fast fabkit_texture)
fabkit_add_test(test_cell_mesh texture/test_cell_mesh.cpp fast fabkit_texture fabkit_core_repair)
fabkit_add_test(test_slicer apps/test_slicer.cpp slow fabkit_core_base)
target_link_libraries(test_slicer PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_slicer fabkit)
fabkit_add_test(test_refinement texture/test_refinement.cpp slow fabkit_texture)
target_compile_definitions(test_refinement PRIVATE FABKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fabkit_add_test(test_sheets joinery/test_sheets.cpp fast fabkit_joinery)
fabkit_add_test(test_slices joinery/test_slices.cpp fast fabkit_joinery)
fabkit_add_test(test_traces joinery/test_traces.cpp fast fabkit_joinery fabkit_core_field)
fabkit_add_test(test_sampling joinery/test_sampling.cpp fast fabkit_joinery fabkit_core_field)
fabkit_add_test(test_slice_graph joinery/test_slice_graph.cpp fast fabkit_joinery)
