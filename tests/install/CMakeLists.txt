# install/consumer: installs this build into a scratch prefix, then builds and runs a tiny project
# that uses it only through find_package(SatStereo) (with OpenCV under another prefix) and through
# pkg-config (run_consumer.cmake).
set(consumer_work "${CMAKE_CURRENT_BINARY_DIR}/consumer_work")
add_test(NAME install/consumer
  COMMAND ${CMAKE_COMMAND}
    -DSATSTEREO_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${consumer_work}
    -DSANITIZE=${SATSTEREO_SANITIZE}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DOPENCV_DIR=${OpenCV_DIR}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DSHARED=${SATSTEREO_BUILD_SHARED}
    -DTWINS=${SATSTEREO_SHARED_TWINS}
    -DPYTHON_INSTALL_DIR=${SATSTEREO_PYTHON_INSTALL_DIR}
    -DPYTHON=${SATSTEREO_PYTHON}
    -DVERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install/consumer PROPERTIES TIMEOUT 600 LABELS install)

# install/deb: the .deb that CPack builds (cmake/SatStereoPackage.cmake), read back with dpkg-deb.
add_test(NAME install/deb
  COMMAND ${CMAKE_COMMAND}
    -DSATSTEREO_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/deb_work
    -DCPACK_COMMAND=${CMAKE_CPACK_COMMAND}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DVERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_deb.cmake)
set_tests_properties(install/deb PROPERTIES TIMEOUT 600 LABELS install)
