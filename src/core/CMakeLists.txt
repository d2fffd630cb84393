# fabkit_core: what every pipeline shares. It is an umbrella over small static parts so that a
# change rebuilds and relinks little; CGAL stays inside the *_cgal.cpp files.
function(fabkit_core_part name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen fabkit_options)
endfunction()

fabkit_core_part(fabkit_core_base mesh.cpp point_index.cpp pseudonormals.cpp oriented_box.cpp rigid_fit.cpp shapes.cpp sparse.cpp units.cpp progress.cpp report.cpp output.cpp version.cpp)
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS
  "FABKIT_VERSION=\"${PROJECT_VERSION}\";FABKIT_GIT_COMMIT=\"${FABKIT_GIT_COMMIT}\"")
target_link_libraries(fabkit_core_base PRIVATE CHOLMOD::CHOLMOD nlohmann_json::nlohmann_json fmt::fmt ${CMAKE_DL_LIBS})

fabkit_core_part(fabkit_core_io io/mesh_io.cpp io/format_common.cpp io/off.cpp io/obj.cpp io/ply.cpp io/stl.cpp
                 io/export_3mf.cpp io/export_glb.cpp io/text_output.cpp shards.cpp)
target_link_libraries(fabkit_core_io PUBLIC fabkit_core_base PRIVATE PkgConfig::LIB3MF TinyGLTF::TinyGLTF fmt::fmt)

fabkit_core_part(fabkit_core_geometry operators.cpp geodesic.cpp spatial_cgal.cpp slicing.cpp polygon2.cpp)
target_link_libraries(fabkit_core_geometry PUBLIC fabkit_core_base PRIVATE CGAL::CGAL PkgConfig::POLYCLIPPING)

fabkit_core_part(fabkit_core_field field/curvature.cpp field/cross_field.cpp field/field_pipeline.cpp)
target_link_libraries(fabkit_core_field PUBLIC fabkit_core_base fabkit_core_repair fabkit_core_io PRIVATE fmt::fmt)

fabkit_core_part(fabkit_core_repair validate_cgal.cpp repair_cgal.cpp)
target_link_libraries(fabkit_core_repair PUBLIC fabkit_core_base PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json)

add_library(fabkit_core INTERFACE)
target_link_libraries(fabkit_core INTERFACE fabkit_core_base fabkit_core_io fabkit_core_geometry
                                            fabkit_core_field fabkit_core_repair)
