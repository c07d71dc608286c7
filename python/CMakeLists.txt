# The Python module (pybind11 over the library): python/satstereo/ (pure Python: options, the Dask
# engine, type stubs) with the compiled satstereo/_satstereo*.so beside it in
# ${CMAKE_BINARY_DIR}/python, which is what PYTHONPATH names for the tests and from a fresh clone;
# `cmake --install` puts the same package under SATSTEREO_PYTHON_INSTALL_DIR of the prefix.
# Debian's interpreter, whose numpy, GDAL bindings and dask the module and its tests use: a pyenv
# python3 earlier in PATH has none of them.
set(Python3_EXECUTABLE "${SATSTEREO_PYTHON}")
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimization (its serial LTRANS doubles the link time for nothing measurable:
# the work is in the static libraries) and no stripping.
pybind11_add_module(satstereo_python MODULE NO_EXTRAS
  src/module.cc
  src/convert.cc
  src/errors.cc
  src/options.cc
  src/bind_rpc.cc
  src/bind_rectify.cc
  src/bind_match.cc
  src/bind_mvs.cc
  src/bind_eval.cc
  src/bind_pipeline.cc)
set(SATSTEREO_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/satstereo")
set_target_properties(satstereo_python PROPERTIES
  OUTPUT_NAME _satstereo
  LIBRARY_OUTPUT_DIRECTORY "${SATSTEREO_PYTHON_PACKAGE_DIR}")
target_link_libraries(satstereo_python PRIVATE
  satstereo::pipeline satstereo::eval satstereo::mvs satstereo::rectify satstereo::sgm satstereo::io
  satstereo::rpc satstereo::geo satstereo::core nlohmann_json::nlohmann_json Eigen3::Eigen)

# The pure-Python files, copied beside the module whenever one changes.
set(SATSTEREO_PYTHON_FILES __init__.py __init__.pyi _options.py dask.py py.typed)
set(copied)
foreach(file IN LISTS SATSTEREO_PYTHON_FILES)
  add_custom_command(OUTPUT "${SATSTEREO_PYTHON_PACKAGE_DIR}/${file}"
    COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/satstereo/${file}"
            "${SATSTEREO_PYTHON_PACKAGE_DIR}/${file}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/satstereo/${file}")
  list(APPEND copied "${SATSTEREO_PYTHON_PACKAGE_DIR}/${file}")
endforeach()
add_custom_target(satstereo_python_files ALL DEPENDS ${copied})
add_dependencies(satstereo_python satstereo_python_files)
set(SATSTEREO_PYTHONPATH "${CMAKE_BINARY_DIR}/python" CACHE INTERNAL "")

install(TARGETS satstereo_python LIBRARY DESTINATION "${SATSTEREO_PYTHON_INSTALL_DIR}/satstereo")
foreach(file IN LISTS SATSTEREO_PYTHON_FILES)
  install(FILES "satstereo/${file}" DESTINATION "${SATSTEREO_PYTHON_INSTALL_DIR}/satstereo")
endforeach()
