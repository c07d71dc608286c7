cmake_minimum_required(VERSION 3.22)
# Script mode (cmake -P): builds the Debian package of this build with CPack, then checks with
# dpkg-deb that it holds the binary, the headers and the CMake and pkg-config files, and that it
# depends on Debian runtime packages (each one known to dpkg here), never on -dev packages.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

include("${CMAKE_CURRENT_LIST_DIR}/run_support.cmake")

run(${CPACK_COMMAND} -G DEB --config "${SATSTEREO_BUILD_DIR}/CPackConfig.cmake" -B "${WORK_DIR}")
file(GLOB packages "${WORK_DIR}/satstereo_${VERSION}_*.deb")
list(LENGTH packages count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "expected one satstereo_${VERSION}_*.deb in ${WORK_DIR}, found: ${packages}")
endif()

run(dpkg-deb --contents "${packages}")
set(contents "${last_output}")
foreach(file usr/bin/satstereo usr/include/satstereo/core/version.h usr/include/satstereo/pipeline/pipeline.h
             usr/${LIBDIR}/cmake/SatStereo/SatStereoConfig.cmake usr/${LIBDIR}/cmake/SatStereo/SatStereoTargets.cmake
             usr/${LIBDIR}/pkgconfig/satstereo.pc usr/${LIBDIR}/satstereo/libsatstereo_wls.so
             usr/share/doc/SatStereo/LICENSE)
  string(FIND "${contents}" "./${file}\n" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the package does not hold ${file}:\n${contents}")
  endif()
endforeach()

run(dpkg-deb --field "${packages}" Depends)
string(STRIP "${last_output}" depends)
message(STATUS "Depends: ${depends}")
string(REPLACE ", " ";" entries "${depends}")
set(names)
foreach(entry IN LISTS entries)
  string(REGEX REPLACE " .*" "" name "${entry}")
  list(APPEND names "${name}")
endforeach()
foreach(required libgdal32 libproj25 libgeographiclib23 libopencv-core406 libopencv-contrib406 libhwy1 libgomp1 libstdc++6)
  if(NOT required IN_LIST names)
    message(FATAL_ERROR "the package does not depend on ${required}: ${depends}")
  endif()
endforeach()
foreach(name IN LISTS names)
  if(name MATCHES "-dev$")
    message(FATAL_ERROR "the package depends on the development package ${name}")
  endif()
  run(dpkg-query --show --showformat=\${Status} "${name}")
  if(NOT last_output MATCHES "installed")
    message(FATAL_ERROR "dependency ${name} is not a package dpkg knows installed: ${last_output}")
  endif()
endforeach()
message(STATUS "package ${packages} holds the binary, headers, CMake and pkg-config files")
