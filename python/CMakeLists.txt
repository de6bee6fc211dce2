# wsmoe._engine, the Python module over the engine (python/engine.cpp), and the package around it: the
# build puts both into build/python/wsmoe, which `PYTHONPATH=build/python` makes importable
# (docs/python.md). Built for Debian's /usr/bin/python3 when pybind11 and its headers are found (the
# top-level CMakeLists.txt looks for them).

set(package_dir ${CMAKE_BINARY_DIR}/python/wsmoe)
# NO_EXTRAS: no link-time optimisation (a slower link for nothing the engine, compiled without it, gains).
pybind11_add_module(wsmoe_python NO_EXTRAS engine.cpp)
set_target_properties(wsmoe_python PROPERTIES OUTPUT_NAME _engine LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(wsmoe_python PRIVATE wsmoe_experiment wsmoe_flags)

# The package's Python files beside the module, copied on every build.
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wsmoe/*.py)
add_custom_target(wsmoe_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${package_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_sources} ${package_dir}
  DEPENDS ${package_sources}
  COMMENT "Copying the wsmoe Python package to ${package_dir}")
add_dependencies(wsmoe_python wsmoe_python_package)
