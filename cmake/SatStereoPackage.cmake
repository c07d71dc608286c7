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
set(CPACK_PACKAGE_CONTACT "satstereo developers")
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libopencv-dev, libopencv-contrib-dev, libeigen3-dev, libceres-dev, libgdal-dev, libproj-dev, libgeographiclib-dev, libhwy-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Classical multi-view stereo for satellite images: RPC models, epipolar rectification, SGM and MGM\n matching, triangulation and median fusion onto a UTM height grid, with semantic labels.")
include(CPack)
