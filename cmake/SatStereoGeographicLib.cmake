# Defines the imported target GeographicLib::GeographicLib from Debian's FindGeographicLib.cmake
# (installed under /usr/share/cmake/geographiclib), which sets variables only.
# Used both when building satstereo and by the installed SatStereoConfig.cmake.
if(NOT TARGET GeographicLib::GeographicLib)
  find_package(GeographicLib QUIET CONFIG)  # upstream builds ship a config with this target
  if(NOT TARGET GeographicLib::GeographicLib)
    list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
    find_package(GeographicLib QUIET MODULE)
    if(GeographicLib_FOUND)
      add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
      set_target_properties(GeographicLib::GeographicLib PROPERTIES
        IMPORTED_LOCATION "${GeographicLib_LIBRARIES}"
        INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}")
    endif()
  endif()
endif()
