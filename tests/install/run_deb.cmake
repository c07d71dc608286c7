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

# Debian's multiarch folder for the libraries (GNUInstallDirs under /usr; the build sets it for any prefix).
if(NOT LIBDIR MATCHES "^lib/[a-z0-9_]+-linux-gnu[a-z0-9_]*$")
  message(FATAL_ERROR "the libraries go to ${LIBDIR}, not lib/<multiarch>")
endif()
run(dpkg-deb --contents "${packages}")
set(contents "${last_output}")
foreach(file usr/bin/satstereo usr/include/satstereo/core/version.h usr/include/satstereo/pipeline/pipeline.h
             usr/${LIBDIR}/cmake/SatStereo/SatStereoConfig.cmake usr/${LIBDIR}/cmake/SatStereo/SatStereoTargets.cmake
             usr/${LIBDIR}/pkgconfig/satstereo.pc usr/${LIBDIR}/satstereo/libsatstereo_wls.so
             usr/share/doc/satstereo/copyright usr/share/doc/satstereo/changelog.gz
             usr/share/man/man1/satstereo.1.gz usr/share/bash-completion/completions/satstereo
             usr/lib/python3/dist-packages/satstereo/__init__.py)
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
foreach(required python3-numpy libgdal32 libproj25 libgeographiclib23 libopencv-core406 libopencv-contrib406 libhwy1 libgomp1 libstdc++6)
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
# Debian's own checker: no error (warnings are printed, not fatal: lintian's opinions change between
# releases).
find_program(LINTIAN lintian)
if(LINTIAN)
  execute_process(COMMAND "${LINTIAN}" --tag-display-limit 0 "${packages}" OUTPUT_VARIABLE report ERROR_VARIABLE ignored)
  message(STATUS "lintian:\n${report}")
  if(report MATCHES "(^|\n)E: ")
    message(FATAL_ERROR "lintian finds errors in ${packages}:\n${report}")
  endif()
elseif(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "lintian is not installed (scripts/bootstrap.sh installs it)")
endif()
message(STATUS "package ${packages} holds the binary, headers, CMake and pkg-config files")
