cmake_minimum_required(VERSION 3.22)
# Script mode (cmake -P): installs the build into a scratch prefix, then builds and runs a consumer
# against it twice, as users do:
# - with CMake, find_package(SatStereo), and OpenCV found under another prefix (OpenCV_DIR given
#   explicitly, a copy of OpenCV's CMake files whose libraries live elsewhere): the link line must
#   name that OpenCV's libraries by path, never as bare -lopencv_* names;
# - with pkg-config and the compiler alone.
set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")

include("${CMAKE_CURRENT_LIST_DIR}/run_support.cmake")

function(expect_consumer_output output)
  if(NOT output MATCHES "consumer ok: 33x5 image, I/O exit code 8, satstereo ${VERSION}, WLS filled")
    message(FATAL_ERROR "unexpected consumer output: ${output}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install "${SATSTEREO_BUILD_DIR}" --prefix "${prefix}")
foreach(file include/satstereo/core/image.h include/satstereo/core/version.h bin/satstereo
             ${LIBDIR}/pkgconfig/satstereo.pc ${LIBDIR}/cmake/SatStereo/SatStereoConfig.cmake
             ${LIBDIR}/satstereo/libsatstereo_wls.so share/doc/satstereo/copyright share/man/man1/satstereo.1.gz
             share/bash-completion/completions/satstereo share/satstereo/config.schema.json)
  if(NOT EXISTS "${prefix}/${file}")
    message(FATAL_ERROR "${file} was not installed")
  endif()
endforeach()

# The man page renders without a warning and holds every command; the completion completes commands
# and options in bash; the schema is the CLI's.
execute_process(COMMAND man --warnings -l "${prefix}/share/man/man1/satstereo.1.gz" OUTPUT_VARIABLE page
                ERROR_VARIABLE warnings RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT warnings STREQUAL "")
  message(FATAL_ERROR "man -l satstereo.1.gz failed (${rc}) or warned: ${warnings}")
endif()
foreach(section "satstereo rpc fit" "satstereo eval dsm" "satstereo finish" "EXIT STATUS")
  if(NOT page MATCHES "${section}")
    message(FATAL_ERROR "the man page lacks ${section}")
  endif()
endforeach()
foreach(case "satstereo rp|rpc" "satstereo rpc f|fit" "satstereo dsm --fill|--fill-holes" "satstereo run --ind|--index")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 line)
  list(GET parts 1 expected)
  execute_process(COMMAND bash -c "source '${prefix}/share/bash-completion/completions/satstereo'; COMP_WORDS=(${line}); COMP_CWORD=$(( \${#COMP_WORDS[@]} - 1 )); _satstereo; echo \"\${COMPREPLY[*]}\""
                  OUTPUT_VARIABLE completed RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT " ${completed} " MATCHES " ${expected}[ \n]")
    message(FATAL_ERROR "bash completion of '${line}' gave '${completed}', not ${expected}")
  endif()
endforeach()
run("${prefix}/bin/satstereo" config --schema)
file(READ "${prefix}/share/satstereo/config.schema.json" installed_schema)
if(NOT installed_schema STREQUAL last_output)
  message(FATAL_ERROR "the installed config.schema.json is not satstereo config --schema")
endif()

# OpenCV under another prefix: its CMake files copied, its headers and libraries linked in.
get_filename_component(opencv_prefix "${OPENCV_DIR}/../../../.." ABSOLUTE)
file(RELATIVE_PATH opencv_cmake_dir "${opencv_prefix}" "${OPENCV_DIR}")
get_filename_component(opencv_lib_dir "${OPENCV_DIR}/../.." ABSOLUTE)
file(RELATIVE_PATH opencv_lib_rel "${opencv_prefix}" "${opencv_lib_dir}")
set(moved "${WORK_DIR}/opt/opencv")
file(COPY "${OPENCV_DIR}/" DESTINATION "${moved}/${opencv_cmake_dir}")
file(GLOB opencv_libraries "${opencv_lib_dir}/libopencv_*.so*")
foreach(library IN LISTS opencv_libraries)
  get_filename_component(name "${library}" NAME)
  file(CREATE_LINK "${library}" "${moved}/${opencv_lib_rel}/${name}" SYMBOLIC)
endforeach()
file(MAKE_DIRECTORY "${moved}/include")
file(CREATE_LINK "${opencv_prefix}/include/opencv4" "${moved}/include/opencv4" SYMBOLIC)

set(extra)
set(sanitize_flags)
if(SANITIZE)
  set(sanitize_flags -fsanitize=address,undefined)
  list(APPEND extra "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
# CMAKE_PREFIX_PATH only: nothing of the build tree is visible to the consumer.
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -DCMAKE_PREFIX_PATH=${prefix}
    "-DOpenCV_DIR=${moved}/${opencv_cmake_dir}" -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release
    ${extra})
run(${CMAKE_COMMAND} --build "${build}" -j 2)
file(READ "${build}/CMakeFiles/consumer.dir/link.txt" link_line)
if(link_line MATCHES "-lopencv_")
  message(FATAL_ERROR "the consumer links OpenCV by bare names, not through OpenCV_DIR:\n${link_line}")
endif()
# The static archives put OpenCV's libraries on the link line; the shared libraries link them
# themselves, and the line shows the folder they are found in (-rpath-link). ximgproc is not among
# them: WLS loads it through its plug-in.
set(expected "${moved}/${opencv_lib_rel}/libopencv_core")
if(SHARED)
  set(expected "-rpath-link,${moved}/${opencv_lib_rel}")
endif()
if(NOT link_line MATCHES "${expected}")
  message(FATAL_ERROR "the consumer does not link the OpenCV of OpenCV_DIR (${moved}):\n${link_line}")
endif()
if(link_line MATCHES "ximgproc")
  message(FATAL_ERROR "the consumer links OpenCV ximgproc, which only WLS's plug-in should load:\n${link_line}")
endif()
run("${build}/consumer")
expect_consumer_output("${last_output}")
# WLS through the installed plug-in itself.
run(${CMAKE_COMMAND} -E env "SATSTEREO_WLS_PLUGIN=${prefix}/${LIBDIR}/satstereo/libsatstereo_wls.so" "${build}/consumer")
expect_consumer_output("${last_output}")

# pkg-config and the compiler alone.
set(ENV{PKG_CONFIG_PATH} "${prefix}/${LIBDIR}/pkgconfig")
# The linker takes the shared libraries when they are there (a shared build, or the static build's
# shared twins): the consumer finds them through its RPATH.
set(rpath "-Wl,-rpath,${prefix}/${LIBDIR}")
run(pkg-config --cflags --libs satstereo)
string(STRIP "${last_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run(${CXX_COMPILER} -O1 ${sanitize_flags} "${CONSUMER_SOURCE_DIR}/main.cc" -o "${WORK_DIR}/consumer_pc" ${flags} ${rpath})
run("${WORK_DIR}/consumer_pc")
expect_consumer_output("${last_output}")
# With shared libraries installed (a shared build, or the shared twins of the static one) the
# pkg-config consumer runs on them (the prefix's), WLS included (its plug-in found from libsatstereo_sgm).
if(SHARED OR TWINS)
  run(ldd "${WORK_DIR}/consumer_pc")
  if(NOT last_output MATCHES "libsatstereo_core\\.so[.0-9]* => ${prefix}/${LIBDIR}/")
    message(FATAL_ERROR "the pkg-config consumer does not run on the prefix's shared libraries:\n${last_output}")
  endif()
endif()

# The installed program finds the installed plug-in beside itself (before the build tree's): its
# --json names the plug-in that filtered.
run("${prefix}/bin/satstereo" synth --out "${WORK_DIR}/scene" --preset tiny -q)
set(view "${WORK_DIR}/scene/view_00.ntf")
run(${CMAKE_COMMAND} -E env --unset=SATSTEREO_WLS_PLUGIN "${prefix}/bin/satstereo" match "${view}" "${view}"
    --out "${WORK_DIR}/d.tif" --disparity-range 0 7 --wls --json -q)
string(JSON plugin GET "${last_output}" wls plugin)
file(REAL_PATH "${prefix}/${LIBDIR}/satstereo/libsatstereo_wls.so" expected_plugin)
file(REAL_PATH "${plugin}" found_plugin)
if(NOT found_plugin STREQUAL expected_plugin)
  message(FATAL_ERROR "the installed satstereo loaded ${plugin}, not ${expected_plugin}")
endif()
# So does the installed Python package, from its own folder.
set(python_package "${prefix}/${PYTHON_INSTALL_DIR}")
if(PYTHON AND PYTHON_INSTALL_DIR AND EXISTS "${python_package}/satstereo/__init__.py")
  file(WRITE "${WORK_DIR}/wls.py" "import numpy as np\nimport satstereo as s\n"
       "image = np.full((30, 40), 100, np.uint16)\n"
       "result = s.match(image, image, min_disparity=0, max_disparity=7)\n"
       "print(s.wls(image, result, 0, 7)['summary']['plugin'])\n")
  run(${CMAKE_COMMAND} -E env --unset=SATSTEREO_WLS_PLUGIN "PYTHONPATH=${python_package}" "${PYTHON}" "${WORK_DIR}/wls.py")
  string(STRIP "${last_output}" python_plugin)
  file(REAL_PATH "${python_plugin}" found_plugin)
  if(NOT found_plugin STREQUAL expected_plugin)
    message(FATAL_ERROR "the installed Python package loaded ${python_plugin}, not ${expected_plugin}")
  endif()
endif()

run("${prefix}/bin/satstereo" --version)
if(NOT last_output STREQUAL "satstereo ${VERSION}\n")
  message(FATAL_ERROR "satstereo --version printed '${last_output}', not satstereo ${VERSION}")
endif()
message(STATUS "installed package works with CMake (OpenCV from ${moved}) and pkg-config: ${last_output}")
