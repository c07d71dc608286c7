# The Debian packages of the installed tree: `cpack -G DEB` in the build folder. Their dependencies are
# the Debian 12 runtime packages of the libraries they hold, found by dpkg-shlibdeps; a project that
# links the libraries also needs the -dev packages scripts/bootstrap.sh lists, suggested by satstereo.
# - satstereo: the CLI, the Python module, the static archives, headers, CMake and pkg-config files,
#   the man page, the completion, the schema;
# - libsatstereo<major> (with SATSTEREO_SHARED_TWINS): the shared libraries and the WLS plug-in, with
#   their shlibs file and ldconfig's trigger.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME satstereo)
set(CPACK_PACKAGE_VENDOR "satstereo")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
# No CPACK_PACKAGE_DESCRIPTION_SUMMARY: CPack would put it before each package's own synopsis (the
# first line of CPACK_DEBIAN_<COMPONENT>_DESCRIPTION below).
set(CPACK_PACKAGE_CONTACT "${SATSTEREO_MAINTAINER}")
set(CPACK_STRIP_FILES ON)  # Debian ships stripped binaries (lintian: unstripped-binary-or-object)
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libopencv-dev, libopencv-contrib-dev, libeigen3-dev, libceres-dev, libgdal-dev, libproj-dev, libgeographiclib-dev, libhwy-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Classical multi-view stereo for satellite images: RPC camera models,\n epipolar rectification, SGM and MGM matching, triangulation and median\n fusion onto a map grid, with semantic labels riding along.")
set(satstereo_runtime libsatstereo${PROJECT_VERSION_MAJOR})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL satstereo ${satstereo_runtime})
set(CPACK_DEBIAN_SATSTEREO_PACKAGE_NAME satstereo)
# The Python module (dist-packages/satstereo) imports NumPy; dpkg-shlibdeps sees the libraries only.
set(CPACK_DEBIAN_SATSTEREO_PACKAGE_DEPENDS "${satstereo_runtime} (= ${PROJECT_VERSION}), python3 (>= 3.11), python3-numpy")
string(TOUPPER "${satstereo_runtime}" runtime_upper)
set(CPACK_DEBIAN_${runtime_upper}_PACKAGE_NAME ${satstereo_runtime})
set(CPACK_DEBIAN_${runtime_upper}_PACKAGE_SECTION libs)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
# Each package's description: its synopsis, then the extended text (CPack indents it).
set(CPACK_DEBIAN_SATSTEREO_DESCRIPTION
    "DSMs and label maps from incidental satellite images with RPC camera models\nClassical multi-view stereo for satellite images: RPC camera models,\nepipolar rectification, SGM and MGM matching, triangulation and median\nfusion onto a map grid, with semantic labels riding along.")
set(CPACK_DEBIAN_${runtime_upper}_DESCRIPTION
    "satstereo's shared libraries\nThe modules of satstereo (RPC models, rectification, matching, fusion, the\npipeline) as shared libraries, and the plug-in of its WLS filter.")
# ldconfig through dpkg's trigger (CPack's postinst and postrm would call it themselves).
set(triggers "${CMAKE_CURRENT_BINARY_DIR}/debian/${satstereo_runtime}/triggers")
file(WRITE "${triggers}" "activate-noawait ldconfig\n")
set(CPACK_DEBIAN_${runtime_upper}_PACKAGE_CONTROL_EXTRA "${triggers}")
set(CPACK_DEBIAN_${runtime_upper}_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
