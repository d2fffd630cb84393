# fabkit_joinery: the mesh-joinery pipeline (thesis chapter 3): traces, sampling, ribbons, slice
# graph, splits, insertions, labels, sheets, and the entry point joinery::build. Depends on core only.
add_library(fabkit_joinery STATIC
  stroke_font.cpp
  sheets.cpp
  sheet_labels.cpp
  sheet_files.cpp
  assembly_html.cpp
  slices.cpp
  traces.cpp
  sampling.cpp
  regularize.cpp
  slice_graph.cpp
  insertion.cpp
  isoperimetric.cpp
  field_structure.cpp
  assembly.cpp
  mate_labels.cpp
  pipeline.cpp
  outputs.cpp
)
target_include_directories(fabkit_joinery PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fabkit_joinery PUBLIC fabkit_core_geometry fabkit_core_field fabkit_core_repair fabkit_core_io
                                     fabkit_core_base fabkit_options)
