cmake_minimum_required(VERSION 3.22)
# Script mode (cmake -P): builds the Debian packages of this build with CPack, then checks with
# dpkg-deb their layout (the binary, headers, CMake and pkg-config files and the Python module in
# satstereo; the shared libraries and the WLS plug-in in libsatstereo<major>, in the multiarch folder),
# that they depend on Debian runtime packages (each one known to dpkg here), never on -dev packages,
# and runs lintian on both (no error).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

include("${CMAKE_CURRENT_LIST_DIR}/run_support.cmake")

string(REGEX MATCH "^[0-9]+" major "${VERSION}")
set(runtime "libsatstereo${major}")

run(${CPACK_COMMAND} -G DEB --config "${SATSTEREO_BUILD_DIR}/CPackConfig.cmake" -B "${WORK_DIR}")
function(package_of name output)
  file(GLOB found "${WORK_DIR}/${name}_${VERSION}_*.deb")
  list(LENGTH found count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "expected one ${name}_${VERSION}_*.deb in ${WORK_DIR}, found: ${found}")
  endif()
  set(${output} "${found}" PARENT_SCOPE)
endfunction()
package_of(satstereo package)
package_of(${runtime} runtime_package)

# Debian's multiarch folder for the libraries (GNUInstallDirs under /usr; the build sets it for any prefix).
if(NOT LIBDIR MATCHES "^lib/[a-z0-9_]+-linux-gnu[a-z0-9_]*$")
  message(FATAL_ERROR "the libraries go to ${LIBDIR}, not lib/<multiarch>")
endif()

function(expect_files deb)
  run(dpkg-deb --contents "${deb}")
  foreach(file IN LISTS ARGN)
    string(FIND "${last_output}" "./${file}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${deb} does not hold ${file}:\n${last_output}")
    endif()
  endforeach()
endfunction()
expect_files("${package}" usr/bin/satstereo usr/include/satstereo/core/version.h
             usr/include/satstereo/pipeline/pipeline.h usr/${LIBDIR}/cmake/SatStereo/SatStereoConfig.cmake
             usr/${LIBDIR}/cmake/SatStereo/SatStereoTargets.cmake usr/${LIBDIR}/pkgconfig/satstereo.pc
             usr/${LIBDIR}/libsatstereo_core.a "usr/${LIBDIR}/libsatstereo_core.so -> libsatstereo_core.so.${major}"
             usr/share/doc/satstereo/copyright usr/share/doc/satstereo/changelog.gz
             usr/share/man/man1/satstereo.1.gz usr/share/bash-completion/completions/satstereo
             usr/lib/python3/dist-packages/satstereo/__init__.py)
expect_files("${runtime_package}" usr/${LIBDIR}/libsatstereo_core.so.${VERSION}
             "usr/${LIBDIR}/libsatstereo_core.so.${major} -> libsatstereo_core.so.${VERSION}"
             usr/${LIBDIR}/libsatstereo_pipeline.so.${VERSION} usr/${LIBDIR}/satstereo/libsatstereo_wls.so
             usr/share/doc/${runtime}/copyright usr/share/doc/${runtime}/changelog.gz)
run(dpkg-deb --contents "${runtime_package}")
if(last_output MATCHES "\\.a\n" OR last_output MATCHES "usr/include")
  message(FATAL_ERROR "${runtime} holds development files:\n${last_output}")
endif()
# The shared library package says which sonames it provides (the shlibs file) and runs ldconfig by
# dpkg's trigger.
run(dpkg-deb --info "${runtime_package}" shlibs)
if(NOT last_output MATCHES "libsatstereo_core ${major} ${runtime} \\(= ${VERSION}\\)")
  message(FATAL_ERROR "${runtime}'s shlibs file does not name libsatstereo_core: ${last_output}")
endif()

# Depends: Debian runtime packages only, each known to dpkg here; satstereo needs its libraries'
# package at this version and NumPy.
function(check_depends deb)
  run(dpkg-deb --field "${deb}" Depends)
  string(STRIP "${last_output}" depends)
  message(STATUS "${deb}: Depends: ${depends}")
  string(REPLACE ", " ";" entries "${depends}")
  set(names)
  foreach(entry IN LISTS entries)
    string(REGEX REPLACE " .*" "" name "${entry}")
    list(APPEND names "${name}")
  endforeach()
  foreach(required IN LISTS ARGN)
    if(NOT required IN_LIST names)
      message(FATAL_ERROR "${deb} does not depend on ${required}: ${depends}")
    endif()
  endforeach()
  foreach(name IN LISTS names)
    if(name MATCHES "-dev$")
      message(FATAL_ERROR "${deb} depends on the development package ${name}")
    endif()
    if(name STREQUAL "${runtime}")
      continue()  # this build's own
    endif()
    run(dpkg-query --show --showformat=\${Status} "${name}")
    if(NOT last_output MATCHES "installed")
      message(FATAL_ERROR "dependency ${name} is not a package dpkg knows installed: ${last_output}")
    endif()
  endforeach()
endfunction()
check_depends("${package}" ${runtime} python3-numpy libgdal32 libproj25 libgeographiclib23 libopencv-core406
              libhwy1 libgomp1 libstdc++6)
# The WLS plug-in (OpenCV ximgproc) is the libraries' package's.
check_depends("${runtime_package}" libgdal32 libproj25 libopencv-core406 libopencv-contrib406 libhwy1 libgomp1
              libstdc++6)

# Debian's own checker: no error (warnings are printed, not fatal: lintian's opinions change between
# releases).
find_program(LINTIAN lintian)
if(LINTIAN)
  foreach(deb IN ITEMS "${package}" "${runtime_package}")
    execute_process(COMMAND "${LINTIAN}" --tag-display-limit 0 "${deb}" OUTPUT_VARIABLE report ERROR_VARIABLE ignored)
    message(STATUS "lintian ${deb}:\n${report}")
    if(report MATCHES "(^|\n)E: ")
      message(FATAL_ERROR "lintian finds errors in ${deb}:\n${report}")
    endif()
  endforeach()
elseif(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "lintian is not installed (scripts/bootstrap.sh installs it)")
endif()
message(STATUS "${package} and ${runtime_package}: Debian's layout")
