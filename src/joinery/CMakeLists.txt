# fabkit_joinery: laser-cut output of the mesh-joinery pipeline (thesis chapter 3): stroke-font
# labels, kerf compensation, sheet packing, SVG/DXF per sheet. Depends on core only.
add_library(fabkit_joinery STATIC
  stroke_font.cpp
  sheets.cpp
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
)
target_include_directories(fabkit_joinery PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fabkit_joinery PUBLIC fabkit_core_geometry fabkit_core_base fabkit_options)
