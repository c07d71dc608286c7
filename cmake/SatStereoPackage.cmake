# A Debian package of the installed tree (binary, static or shared libraries, headers, CMake and
# pkg-config files): `cpack -G DEB` in the build folder. Its dependencies are the Debian 12 runtime
# packages of the libraries the binary loads, found by dpkg-shlibdeps; a project that links the
# libraries also needs the -dev packages scripts/bootstrap.sh lists, suggested by the package.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME satstereo)
set(CPACK_PACKAGE_VENDOR "satstereo")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "DSMs and label maps from incidental satellite images with RPC camera models")
set(CPACK_PACKAGE_CONTACT "${SATSTEREO_MAINTAINER}")
set(CPACK_STRIP_FILES ON)  # Debian ships stripped binaries (lintian: unstripped-binary-or-object)
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The Python module (dist-packages/satstereo) imports NumPy; dpkg-shlibdeps sees the libraries only.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3-numpy")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libopencv-dev, libopencv-contrib-dev, libeigen3-dev, libceres-dev, libgdal-dev, libproj-dev, libgeographiclib-dev, libhwy-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Classical multi-view stereo for satellite images: RPC camera models,\n epipolar rectification, SGM and MGM matching, triangulation and median\n fusion onto a map grid, with semantic labels riding along.")
include(CPack)
