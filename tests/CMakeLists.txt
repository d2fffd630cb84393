find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so a change rebuilds little and ctest runs them in parallel.
# Labels: "fast" (default suite, also under sanitizers) or "slow" (ctest -L slow).
# Each test links only the core parts it needs (plus fabkit_core_io for loading models).
# Helpers every test links: model paths, temporary folders, tool checks, the GLB reader.
add_library(fabkit_testing STATIC testing.cpp glb_reader.cpp)
target_include_directories(fabkit_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fabkit_testing PUBLIC fabkit_core_io GTest::gtest PRIVATE TinyGLTF::TinyGLTF)
# The checkout's paths go into testing.cpp alone (testing.h turns them into functions), so the test
# files compile alike in every clone and ccache serves a fresh clone's build.
target_compile_definitions(fabkit_testing PRIVATE
  FABKIT_BUILD_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes"
  FABKIT_BUILD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  FABKIT_BUILD_TEST_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools"
  FABKIT_BUILD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FABKIT_BUILD_BINARY="$<TARGET_FILE:fabkit>")

function(fabkit_add_test name source label)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} fabkit_testing GTest::gtest GTest::gtest_main)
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
fabkit_add_test(test_shards core/test_shards.cpp fast fabkit_core_io)
fabkit_add_test(test_cli apps/test_cli.cpp fast fabkit_core_base)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli fabkit)

fabkit_add_test(test_enumerate texture/test_enumerate.cpp fast fabkit_texture)
fabkit_add_test(test_pattern texture/test_pattern.cpp fast fabkit_texture)
fabkit_add_test(test_elasticity texture/test_elasticity.cpp fast fabkit_texture)
fabkit_add_test(test_voxel_homogenize texture/test_voxel_homogenize.cpp fast fabkit_texture)
fabkit_add_test(test_tet_homogenize texture/test_tet_homogenize.cpp fast fabkit_texture)
fabkit_add_test(test_cell_mesh texture/test_cell_mesh.cpp fast fabkit_texture fabkit_core_repair)
fabkit_add_test(test_shape_derivative texture/test_shape_derivative.cpp fast fabkit_texture)
fabkit_add_test(test_coverage texture/test_coverage.cpp fast fabkit_texture)
fabkit_add_test(test_library_sweep texture/test_library_sweep.cpp fast fabkit_texture)
# Numerically heavy checks (tens of meshes and cell problems, 10× slower instrumented): in the
# Release pass only; the sanitizer tree runs the unit checks of the same code.
if(NOT FABKIT_SANITIZE)
  fabkit_add_test(test_shape_derivative_fd texture/test_shape_derivative_fd.cpp fast fabkit_texture)
  fabkit_add_test(test_fit texture/test_fit.cpp fast fabkit_texture)
  # The small library the CLI tests read is built once, by a fixture test, into the build tree:
  # FABKIT_TEST_LIBRARY names the folder, which holds the library (lib/) and its options
  # (options.txt, read by the sharded rebuild).
  set(cli_library_dir ${CMAKE_CURRENT_BINARY_DIR}/cli_library_fixture)
  set(cli_library_options "--topologies 4,36,39,50,53,61,73 --variants 6 --fine-variants 12 \
--sweep-resolution 10 --fine-resolution 10 --grid 6 6 --max-iterations 10 --fit-resolution 12 \
--resolution 12 --seeds 2 --frontier-rounds 1")
  add_executable(test_cli_library apps/test_cli_library.cpp)
  target_link_libraries(test_cli_library PRIVATE fabkit_core_base fabkit_testing GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  add_dependencies(test_cli_library fabkit)
  add_test(NAME CliLibrary.BuildTheSmallLibrary
           COMMAND sh -c "rm -rf '${cli_library_dir}' && mkdir -p '${cli_library_dir}' && \
echo '${cli_library_options}' > '${cli_library_dir}/options.txt' && \
exec '$<TARGET_FILE:fabkit>' texture library build -q -o '${cli_library_dir}/lib' ${cli_library_options} --threads 1")
  set_tests_properties(CliLibrary.BuildTheSmallLibrary PROPERTIES LABELS fast FIXTURES_SETUP cli_library)
  gtest_discover_tests(test_cli_library DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast FIXTURES_REQUIRED cli_library
                       ENVIRONMENT FABKIT_TEST_LIBRARY=${cli_library_dir})
  fabkit_add_test(test_cli_library_slow apps/test_cli_library.cpp slow fabkit_core_base)
  target_link_libraries(test_cli_library_slow PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli_library_slow PRIVATE FABKIT_SLOW_TESTS)
  add_dependencies(test_cli_library_slow fabkit)
endif()
# The texture library built as Slurm job arrays (a single-node Slurm started by the script).
add_test(NAME SlurmLibraryArray COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_library_array.sh
         $<TARGET_FILE:fabkit> ${PROJECT_SOURCE_DIR})
set_tests_properties(SlurmLibraryArray PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL ON)
fabkit_add_test(test_slicer apps/test_slicer.cpp slow fabkit_core_base fabkit_core_io)
target_link_libraries(test_slicer PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_slicer fabkit)
fabkit_add_test(test_refinement texture/test_refinement.cpp slow fabkit_texture)
fabkit_add_test(test_sheets joinery/test_sheets.cpp fast fabkit_joinery)
fabkit_add_test(test_slices joinery/test_slices.cpp fast fabkit_joinery)
fabkit_add_test(test_traces joinery/test_traces.cpp fast fabkit_joinery fabkit_core_field)
fabkit_add_test(test_sampling joinery/test_sampling.cpp fast fabkit_joinery fabkit_core_field)
fabkit_add_test(test_slice_graph joinery/test_slice_graph.cpp fast fabkit_joinery)
fabkit_add_test(test_field_structure joinery/test_field_structure.cpp fast fabkit_joinery)
fabkit_add_test(test_regularize joinery/test_regularize.cpp fast fabkit_joinery)
fabkit_add_test(test_insertion joinery/test_insertion.cpp fast fabkit_joinery)
fabkit_add_test(test_assembly joinery/test_assembly.cpp fast fabkit_joinery)
fabkit_add_test(test_isoperimetric joinery/test_isoperimetric.cpp fast fabkit_joinery)
fabkit_add_test(test_assembly_html joinery/test_assembly_html.cpp fast fabkit_joinery)
fabkit_add_test(test_joinery_pipeline joinery/test_pipeline.cpp fast fabkit_joinery)
fabkit_add_test(test_patches flexmold/test_patches.cpp fast fabkit_flexmold fabkit_core_field)
fabkit_add_test(test_shell_sim flexmold/test_shell_sim.cpp fast fabkit_flexmold)
fabkit_add_test(test_vents flexmold/test_vents.cpp fast fabkit_flexmold)
fabkit_add_test(test_remesh flexmold/test_remesh.cpp fast fabkit_flexmold)
fabkit_add_test(test_mold_solid flexmold/test_mold_solid.cpp fast fabkit_flexmold fabkit_core_repair)
fabkit_add_test(test_cut_optimizer flexmold/test_cut_optimizer.cpp fast fabkit_flexmold)
fabkit_add_test(test_cut_optimizer_slow flexmold/test_cut_optimizer.cpp slow fabkit_flexmold)
target_compile_definitions(test_cut_optimizer_slow PRIVATE FABKIT_SLOW_TESTS)

# The Python bindings, one ctest test per pytest function (so ctest -j runs them side by side).
if(FABKIT_BUILD_PYTHON)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fabkit.py)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fabkit.py python_tests REGEX "^def test_")
  foreach(line IN LISTS python_tests)
    string(REGEX REPLACE "^def (test_[a-z0-9_]+).*" "\\1" name "${line}")
    add_test(NAME python.${name}
             COMMAND ${FABKIT_PYTHON} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fabkit.py::${name})
    set_tests_properties(python.${name} PROPERTIES LABELS fast ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FABKIT_BINARY=$<TARGET_FILE:fabkit>;FABKIT_DATA_DIR=${PROJECT_SOURCE_DIR}/data/meshes;FABKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
