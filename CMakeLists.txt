cmake_minimum_required(VERSION 3.22)
project(SatStereo VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the kernels are the product, and a Debug build is 10-50x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SATSTEREO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SATSTEREO_WERROR "Treat compiler warnings as errors" OFF)
option(SATSTEREO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SATSTEREO_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" ON)
# Shared libraries (libsatstereo_<module>.so) instead of static archives; the installed binary finds
# them through its RPATH ($ORIGIN/../lib...).
option(SATSTEREO_BUILD_SHARED "Build the modules as shared libraries" OFF)
# Beside the static archives, their shared twins from the same objects (compiled once): the
# libsatstereo0 package's libraries. Off with SATSTEREO_BUILD_SHARED (the modules are shared then),
# and in sanitizer and fuzz builds (nothing there installs).
# The Python module (python/, pybind11). Off in sanitizer builds: the interpreter is not instrumented,
# so the module would need ASan preloaded into it.
option(SATSTEREO_BUILD_PYTHON "Build the Python module satstereo (pybind11)" ON)
set(SATSTEREO_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python interpreter the module is built for")
# Debian's layout for modules of every python3 (/usr/lib/python3/dist-packages with the prefix /usr).
set(SATSTEREO_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
set(BUILD_SHARED_LIBS ${SATSTEREO_BUILD_SHARED})
# The libFuzzer targets of fuzz/ (scripts/fuzz.sh): clang, every library instrumented for coverage,
# ASan and UBSan; the CLI, the tests and the benchmarks are not built.
option(SATSTEREO_FUZZ "Build the libFuzzer targets (clang only) instead of the CLI, tests and benchmarks" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
# Who answers for the package (the .deb's Maintainer and its changelog's signature).
set(SATSTEREO_MAINTAINER "satstereo developers <satstereo@users.noreply.github.com>")
# Debian's layout whatever the prefix (GNUInstallDirs gives lib/<multiarch> for /usr only, and the .deb
# is laid out with this build's folders): libraries in the multiarch folder, the documentation under
# the package's name (share/doc/satstereo/copyright, as Debian wants it).
if(CMAKE_LIBRARY_ARCHITECTURE AND NOT DEFINED CACHE{CMAKE_INSTALL_LIBDIR})
  set(CMAKE_INSTALL_LIBDIR "lib/${CMAKE_LIBRARY_ARCHITECTURE}" CACHE PATH "Object code libraries (lib/<multiarch>)")
endif()
if(NOT DEFINED CACHE{CMAKE_INSTALL_DOCDIR})
  set(CMAKE_INSTALL_DOCDIR "share/doc/satstereo" CACHE PATH "Documentation (share/doc/satstereo)")
endif()
include(GNUInstallDirs)
if(SATSTEREO_BUILD_SHARED)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
include(SatStereoDependencies)
include(SatStereoModule)

add_compile_options(-Wall -Wextra)
# Highway 1.0 compiles its AVX3_DL target (Ice Lake / Zen 4 and later: VPOPCNTDQ, VBMI2, ...) only on
# request; the census Hamming distances gain a native 64-bit popcount from it. Every satstereo
# translation unit sees the same target list, so the tests force and check that target as well.
add_compile_definitions(HWY_WANT_AVX3_DL)
if(SATSTEREO_WERROR)
  add_compile_options(-Werror)
endif()
if(SATSTEREO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SATSTEREO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SATSTEREO_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
  set(SATSTEREO_BUILD_TESTS OFF)
  set(SATSTEREO_BUILD_BENCHMARKS OFF)
endif()

if(NOT DEFINED SATSTEREO_SHARED_TWINS)
  set(SATSTEREO_SHARED_TWINS ON)
  if(SATSTEREO_BUILD_SHARED OR SATSTEREO_SANITIZE OR SATSTEREO_FUZZ)
    set(SATSTEREO_SHARED_TWINS OFF)
  endif()
endif()
option(SATSTEREO_SHARED_TWINS "Also build shared twins of the static modules (the libsatstereo package)"
       ${SATSTEREO_SHARED_TWINS})
# Every install() without a component belongs to the satstereo package (cmake/SatStereoPackage.cmake);
# the shared twins and the WLS plug-in to libsatstereo<major>.
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME satstereo)

# Modules in dependency order (docs/architecture.md): each only uses those before it.
set(SATSTEREO_MODULES core geo rpc io draw sgm synth rectify mvs eval pipeline)
foreach(module IN LISTS SATSTEREO_MODULES)
  add_subdirectory(lib/${module})
endforeach()

if(SATSTEREO_FUZZ)
  add_subdirectory(fuzz)
else()
  add_subdirectory(apps/satstereo)
  if(SATSTEREO_BUILD_PYTHON AND NOT SATSTEREO_SANITIZE)
    add_subdirectory(python)
  endif()
endif()

if(SATSTEREO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SATSTEREO_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt")
  add_subdirectory(benchmarks)
endif()

# Installable CMake package: find_package(SatStereo) -> satstereo::core, satstereo::geo, ...
include(CMakePackageConfigHelpers)
set(SATSTEREO_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/SatStereo")
install(EXPORT SatStereoTargets NAMESPACE satstereo:: DESTINATION "${SATSTEREO_CMAKE_INSTALL_DIR}")
configure_package_config_file(cmake/SatStereoConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/SatStereoConfig.cmake"
  INSTALL_DESTINATION "${SATSTEREO_CMAKE_INSTALL_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/SatStereoConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
# pkg-config: satstereo.pc lists the modules' libraries, most dependent first, and what they use.
list(REVERSE SATSTEREO_MODULES)
set(SATSTEREO_PC_LIBS "")
foreach(module IN LISTS SATSTEREO_MODULES)
  string(APPEND SATSTEREO_PC_LIBS " -lsatstereo_${module}")
endforeach()
list(REVERSE SATSTEREO_MODULES)
string(REGEX REPLACE "[^/]+" ".." SATSTEREO_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/satstereo.pc.in "${CMAKE_CURRENT_BINARY_DIR}/satstereo.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/satstereo.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
# Debian's machine-readable copyright file (the Apache-2.0 text is Debian's common-licenses one), and
# the changelog a native package carries, gzipped as Debian installs it.
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/copyright"
     "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/\n"
     "Upstream-Name: satstereo\n\n"
     "Files: *\nCopyright: 2026 the satstereo developers\nLicense: Apache-2.0\n\n"
     "License: Apache-2.0\n"
     " Licensed under the Apache License, Version 2.0 (the \"License\"); you may not use this\n"
     " software except in compliance with the License.\n"
     " .\n"
     " On Debian systems, the complete text of the Apache License, Version 2.0 is in\n"
     " /usr/share/common-licenses/Apache-2.0; LICENSE in the sources holds it too.\n")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/copyright" DESTINATION "${CMAKE_INSTALL_DOCDIR}")
string(TIMESTAMP SATSTEREO_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/changelog/changelog"
     "satstereo (${PROJECT_VERSION}) unstable; urgency=medium\n\n"
     "  * Release ${PROJECT_VERSION}: see the README and git log of satstereo.\n\n"
     " -- ${SATSTEREO_MAINTAINER}  ${SATSTEREO_CHANGELOG_DATE}\n")
execute_process(COMMAND gzip -9nc "${CMAKE_CURRENT_BINARY_DIR}/changelog/changelog"
                OUTPUT_FILE "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz" RESULT_VARIABLE SATSTEREO_GZIP_RESULT)
if(NOT SATSTEREO_GZIP_RESULT EQUAL 0)
  message(FATAL_ERROR "gzip of the changelog failed")
endif()
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz" DESTINATION "${CMAKE_INSTALL_DOCDIR}")
# Every Debian package carries both under its own name: the shared libraries' package too.
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/copyright" "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz"
        DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/doc/libsatstereo${PROJECT_VERSION_MAJOR}"
        COMPONENT libsatstereo${PROJECT_VERSION_MAJOR})

install(FILES
  "${CMAKE_CURRENT_BINARY_DIR}/SatStereoConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/SatStereoConfigVersion.cmake"
  cmake/SatStereoGeographicLib.cmake
  DESTINATION "${SATSTEREO_CMAKE_INSTALL_DIR}")

include(SatStereoPackage)
