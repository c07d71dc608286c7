satstereo_add_module(core
  SOURCES
    src/atomic_output.cc
    src/calendar.cc
    src/concurrent_tasks.cc
    src/error.cc
    src/free_memory.cc
    src/huge_pages.cc
    src/image.cc
    src/invocation.cc
    src/label_codes.cc
    src/log.cc
    src/order_statistics.cc
    src/outputs_and_inputs.cc
    src/pixel_fate.cc
    src/streamed_median.cc
    src/thread_count.cc
    src/progress.cc
    src/version.cc
  PRIVATE_DEPS OpenMP::OpenMP_CXX)

# satstereo/core/version.h from project(VERSION): generated into the build tree, installed with the
# other headers.
set(generated "${CMAKE_CURRENT_BINARY_DIR}/generated/include")
configure_file(version.h.in "${generated}/satstereo/core/version.h" @ONLY)
target_include_directories(satstereo_core PUBLIC $<BUILD_INTERFACE:${generated}>)
target_include_directories(${SATSTEREO_COMPILE_TARGET_core} PUBLIC $<BUILD_INTERFACE:${generated}>)
install(FILES "${generated}/satstereo/core/version.h" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/satstereo/core)
