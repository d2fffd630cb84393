# fabkit_texture: elastic textures (thesis chapter 5). Depends on core only.
add_library(fabkit_texture STATIC
  symmetry.cpp
  pattern.cpp
  enumerate.cpp
  wire_io.cpp
  elasticity.cpp
  voxel_homogenize.cpp
  tet_mesh.cpp
  p2_block_solver.cpp
  tet_homogenize.cpp
  strut_field.cpp
  shape_velocity.cpp
  shape_derivative.cpp
  pattern_gradient.cpp
  admissible.cpp
  fit.cpp
  fit_svg.cpp
  fit_two_level.cpp
  library_sweep.cpp
  coverage.cpp
  library.cpp
  library_svg.cpp
  cell_mesh.cpp
  cell_checks.cpp
  tiling.cpp
  cubic_homogenize.cpp
  cell_source.cpp
  enumerate_pipeline.cpp
  tile_pipeline.cpp
  homogenize_pipeline.cpp
)
target_include_directories(fabkit_texture PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fabkit_texture PUBLIC fabkit_core_base fabkit_core_io fabkit_options
                                     PRIVATE nlohmann_json::nlohmann_json CHOLMOD::CHOLMOD Ceres::ceres)
# `texture lookup` without a library reads the one shipped in the repository.
set_source_files_properties(library.cpp PROPERTIES COMPILE_DEFINITIONS
  FABKIT_DEFAULT_TEXTURE_LIBRARY="${PROJECT_SOURCE_DIR}/data/texture-library/library.json")
