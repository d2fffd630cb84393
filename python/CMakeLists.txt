# `import fabkit`: the Python bindings (pybind11, Debian's pybind11-dev), built into
# ${CMAKE_BINARY_DIR}/python for Debian's /usr/bin/python3 (whose numpy and pytest the tests use).
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(fabkit_python MODULE fabkit_module.cpp py_common.cpp py_mesh.cpp py_joinery.cpp
                    py_flexmold.cpp py_texture.cpp)
set_target_properties(fabkit_python PROPERTIES OUTPUT_NAME fabkit
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(fabkit_python PRIVATE fabkit_joinery fabkit_flexmold fabkit_texture fabkit_core
                                            nlohmann_json::nlohmann_json fabkit_options)
set(FABKIT_PYTHON ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
