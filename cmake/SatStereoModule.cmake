# satstereo_add_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates the library target satstereo_<NAME>, aliased satstereo::<NAME>, whose public headers live in
# lib/<NAME>/include/satstereo/<NAME>/ and are included as "satstereo/<NAME>/..." both in the tree and
# once installed.
#
# With SATSTEREO_SHARED_TWINS, the sources compile once (position-independent, as every target is) into
# satstereo_<NAME>_objects, from which both the static archive satstereo_<NAME> (what the CLI, the
# tests and the CMake package link) and its shared twin satstereo_<NAME>_shared (libsatstereo_<NAME>.so.
# <major>, linking the other modules' twins) are made: the shared libraries of the libsatstereo0
# package. SATSTEREO_COMPILE_TARGET_<NAME> names the target that compiles the sources, for a module's
# own compile definitions and include folders.
function(satstereo_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target satstereo_${name})
  set(compile ${target})
  if(SATSTEREO_SHARED_TWINS)
    set(compile ${target}_objects)
    add_library(${compile} OBJECT ${ARG_SOURCES})
    target_include_directories(${compile}
      PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_features(${compile} PUBLIC cxx_std_20)
    target_link_libraries(${compile} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    add_library(${target} STATIC $<TARGET_OBJECTS:${compile}>)
    # The twin links the other modules' twins, never their archives (one copy of each module's code
    # and state per process).
    set(shared_deps ${ARG_PUBLIC_DEPS} ${ARG_PRIVATE_DEPS})
    list(TRANSFORM shared_deps REPLACE "^satstereo::(.+)$" "satstereo_\\1_shared")
    add_library(${target}_shared SHARED $<TARGET_OBJECTS:${compile}>)
    set_target_properties(${target}_shared PROPERTIES OUTPUT_NAME satstereo_${name} VERSION ${PROJECT_VERSION}
                                                      SOVERSION ${PROJECT_VERSION_MAJOR})
    target_link_libraries(${target}_shared PRIVATE ${shared_deps})
    install(TARGETS ${target}_shared
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT libsatstereo${PROJECT_VERSION_MAJOR}
              NAMELINK_COMPONENT satstereo)
  else()
    add_library(${target} ${ARG_SOURCES})
  endif()
  set(SATSTEREO_COMPILE_TARGET_${name} ${compile} PARENT_SCOPE)
  add_library(satstereo::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME satstereo_${name})
  target_include_directories(${target}
    PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE
      ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  install(TARGETS ${target} EXPORT SatStereoTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
