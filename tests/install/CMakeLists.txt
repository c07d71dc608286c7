# install/consumer: installs this build into a scratch prefix, then configures, builds and runs a tiny
# project that uses it only through find_package(SatStereo).
set(consumer_work "${CMAKE_CURRENT_BINARY_DIR}/consumer_work")
add_test(NAME install/consumer
  COMMAND ${CMAKE_COMMAND}
    -DSATSTEREO_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${consumer_work}
    -DSANITIZE=${SATSTEREO_SANITIZE}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install/consumer PROPERTIES TIMEOUT 600 LABELS install)
