# fabkit_flexmold: FlexMolds (thesis chapter 4): patches, extraction simulation, cut optimization,
# the solid mold and its vents, and the entry point flexmold::make_mold. Depends on core.
add_library(fabkit_flexmold STATIC)
target_include_directories(fabkit_flexmold PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fabkit_flexmold PUBLIC fabkit_core_geometry fabkit_core_field fabkit_core_repair fabkit_core_io
                                      fabkit_core_base PRIVATE CGAL::CGAL)
target_sources(fabkit_flexmold PRIVATE patches.cpp patches_cgal.cpp)
target_sources(fabkit_flexmold PRIVATE cast_object.cpp shell_sim.cpp extraction_forces.cpp)
target_sources(fabkit_flexmold PRIVATE vents.cpp)
# The solid: CGAL in offset_surface_cgal.cpp (Mesh_3), cut_prisms_cgal.cpp (hulls) and
# mold_booleans_cgal.cpp (corefinement) only.
target_sources(fabkit_flexmold PRIVATE offset_surface_cgal.cpp cut_prisms_cgal.cpp vent_channels.cpp
                                       mold_booleans_cgal.cpp mold_solid.cpp)
target_sources(fabkit_flexmold PRIVATE remesh_cgal.cpp)
target_sources(fabkit_flexmold PRIVATE cut_optimizer.cpp)
target_sources(fabkit_flexmold PRIVATE initial_layout.cpp pipeline.cpp outputs.cpp)
