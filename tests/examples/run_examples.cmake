cmake_minimum_required(VERSION 3.22)
# Script mode (cmake -P): installs the build into a scratch prefix, then runs the examples against
# that prefix alone, as a user would after `cmake --install`:
# - `import satstereo` from the prefix's dist-packages, and examples/match_tile.py on Middlebury
#   Cones (GDAL's Python bindings read the images, the disparity goes to a PNG);
# - examples/cpp built with find_package(SatStereo) and run on the same pair.
set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
include("${CMAKE_CURRENT_LIST_DIR}/../install/run_support.cmake")

run(${CMAKE_COMMAND} --install "${SATSTEREO_BUILD_DIR}" --prefix "${prefix}")
set(cones "${DATA_DIR}/middlebury_cones_pandora")
if(NOT EXISTS "${cones}/Cones_LEFT.tif")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "test data middlebury_cones_pandora is missing under ${DATA_DIR} (CI=true)")
  endif()
  message("SKIP: test data middlebury_cones_pandora is missing under ${DATA_DIR}")
  return()
endif()

# Python, from the installed package only (the build tree is not on the path).
set(ENV{PYTHONPATH} "${prefix}/${PYTHON_INSTALL_DIR}")
# (No ';' in the -c texts: CMake would split the argument there.)
run(${PYTHON} -c "print(__import__('satstereo').__file__)")
if(NOT last_output MATCHES "^${prefix}/")
  message(FATAL_ERROR "import satstereo did not find the installed package: ${last_output}")
endif()
set(png "${WORK_DIR}/cones.png")
run(${PYTHON} "${SOURCE_DIR}/examples/match_tile.py" "${cones}/Cones_LEFT.tif" "${cones}/Cones_RIGHT.tif" "${png}"
    --tile 0 0 300 375 --range 0 63)
message("${last_output}")
file(READ "${png}" signature LIMIT 8 HEX)
if(NOT signature STREQUAL "89504e470d0a1a0a")
  message(FATAL_ERROR "${png} is not a PNG (${signature})")
endif()
run(${PYTHON} -c "print(*(lambda d: (d.RasterXSize, d.RasterYSize, d.RasterCount))(__import__('osgeo.gdal').gdal.Open('${png}')))")
if(NOT last_output MATCHES "^300 375 3")
  message(FATAL_ERROR "the PNG is not the tile's colour image: ${last_output}")
endif()

# The installed type stubs, as a user's type checker reads them: mypy --strict on the examples and on
# a script that uses every public name (tests/python/typing_check.py).
run(${PYTHON} -m mypy --strict --no-incremental --cache-dir=/dev/null "${SOURCE_DIR}/examples/match_tile.py"
    "${SOURCE_DIR}/tests/python/typing_check.py")
message("${last_output}")

# C++, through find_package(SatStereo).
set(build "${WORK_DIR}/cpp")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/cpp" -B "${build}" -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${build}" -j 2)
run("${build}/match_pair" "${cones}/Cones_LEFT.tif" "${cones}/Cones_RIGHT.tif" "${cones}/Cones_LEFT_GT.tif" 0 63)
message("${last_output}")
if(NOT last_output MATCHES "match_pair ok: EPE ([0-9.]+) px")
  message(FATAL_ERROR "unexpected match_pair output: ${last_output}")
endif()
if(CMAKE_MATCH_1 GREATER 3)
  message(FATAL_ERROR "match_pair's EPE on Cones is ${CMAKE_MATCH_1} px")
endif()
