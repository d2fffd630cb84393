add_executable(fabkit main.cpp cmd_info.cpp cmd_repair.cpp cmd_field.cpp cmd_texture.cpp cmd_texture_tile.cpp cmd_texture_homogenize.cpp cmd_texture_fit.cpp cmd_texture_library.cpp cmd_joinery.cpp cmd_flexmold.cpp cmd_demo.cpp)
target_link_libraries(fabkit PRIVATE fabkit_core fabkit_texture fabkit_joinery fabkit_flexmold CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
