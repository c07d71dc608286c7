# Finds every third-party dependency as an imported target. A missing one stops the
# configuration with the Debian package that provides it (scripts/bootstrap.sh installs them all).

macro(satstereo_require package debian_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR
      "satstereo needs ${package}, which was not found.\n"
      "On Debian/Ubuntu install it with:  apt-get install ${debian_package}\n"
      "(or run scripts/bootstrap.sh, which installs every dependency).")
  endif()
endmacro()

# The OpenCV modules linked; SatStereoConfig.cmake finds the same ones.
set(SATSTEREO_OPENCV_COMPONENTS core imgproc calib3d features2d ximgproc)
satstereo_require(OpenCV "libopencv-dev libopencv-contrib-dev" COMPONENTS ${SATSTEREO_OPENCV_COMPONENTS})
satstereo_require(Eigen3 libeigen3-dev NO_MODULE)
satstereo_require(Ceres libceres-dev)
satstereo_require(GDAL "libgdal-dev gdal-bin" CONFIG)
satstereo_require(PROJ libproj-dev CONFIG)
satstereo_require(OpenMP "g++ (libgomp)")
satstereo_require(hwy libhwy-dev)
satstereo_require(nlohmann_json nlohmann-json3-dev)
satstereo_require(CLI11 libcli11-dev)
if(SATSTEREO_BUILD_TESTS)
  satstereo_require(GTest libgtest-dev)
endif()
if(SATSTEREO_BUILD_BENCHMARKS)
  satstereo_require(benchmark libbenchmark-dev)
endif()

# Debian ships GeographicLib with a Find module only: wrap it in an imported target.
include(SatStereoGeographicLib)
if(NOT TARGET GeographicLib::GeographicLib)
  message(FATAL_ERROR
    "satstereo needs GeographicLib, which was not found.\n"
    "On Debian/Ubuntu install it with:  apt-get install libgeographiclib-dev")
endif()
