# fabkit_flexmold: FlexMolds (thesis chapter 4): patches, extraction simulation, cut optimization,
# the solid mold and its vents, and the entry point flexmold::make_mold. Depends on core.
add_library(fabkit_flexmold STATIC)
target_include_directories(fabkit_flexmold PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fabkit_flexmold PUBLIC fabkit_core_geometry fabkit_core_field fabkit_core_repair fabkit_core_io
                                      fabkit_core_base PRIVATE CGAL::CGAL)
target_sources(fabkit_flexmold PRIVATE patches.cpp patches_cgal.cpp)
target_sources(fabkit_flexmold PRIVATE shell_sim.cpp)
target_sources(fabkit_flexmold PRIVATE mold_solid_cgal.cpp vents.cpp)
target_sources(fabkit_flexmold PRIVATE remesh_cgal.cpp)
target_sources(fabkit_flexmold PRIVATE cut_optimizer.cpp)
target_sources(fabkit_flexmold PRIVATE initial_layout.cpp pipeline.cpp outputs.cpp)
