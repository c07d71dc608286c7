satstereo_add_module(sgm
  SOURCES
    src/coarse_to_fine.cc
    src/disparity_cleanup.cc
    src/disparity_median.cc
    src/eight_bit.cc
    src/full_volume_matcher.cc
    src/image_pyramid.cc
    src/intensity_step.cc
    src/opencv_sgbm.cc
    src/range_kernels.cc
    src/range_kernels_reference.cc
    src/range_matcher.cc
    src/search_ranges.cc
    src/sgm.cc
    src/sgm_kernels.cc
    src/sgm_kernels_reference.cc
    src/strip_costs.cc
    src/subpixel_refinement.cc
    src/sweep_plan.cc
    src/wls_filter.cc
    src/wls_plugin_loader.cc
  PUBLIC_DEPS satstereo::core
  PRIVATE_DEPS hwy::hwy OpenMP::OpenMP_CXX opencv_core opencv_calib3d ${CMAKE_DL_LIBS})

# OpenCV ximgproc's WLS filter as a plug-in loaded when WLS is asked for (src/wls_plugin.h: loading
# ximgproc cost every process 44 ms at start-up). Installed under <libdir>/satstereo/.
add_library(satstereo_wls MODULE src/wls_plugin.cc)
target_link_libraries(satstereo_wls PRIVATE opencv_core opencv_ximgproc)
target_compile_features(satstereo_wls PRIVATE cxx_std_20)
set_target_properties(satstereo_wls PROPERTIES OUTPUT_NAME satstereo_wls PREFIX lib
                                               LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/satstereo"
                                               CXX_VISIBILITY_PRESET hidden)
install(TARGETS satstereo_wls LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/satstereo"
        COMPONENT libsatstereo${PROJECT_VERSION_MAJOR})
set(wls_installed "${CMAKE_INSTALL_FULL_LIBDIR}/satstereo/libsatstereo_wls.so")
file(RELATIVE_PATH wls_from_bindir "${CMAKE_INSTALL_FULL_BINDIR}" "${wls_installed}")
file(RELATIVE_PATH wls_from_python "${CMAKE_INSTALL_PREFIX}/${SATSTEREO_PYTHON_INSTALL_DIR}/satstereo" "${wls_installed}")
target_compile_definitions(${SATSTEREO_COMPILE_TARGET_sgm} PRIVATE
  SATSTEREO_WLS_PLUGIN_FROM_BINDIR="${wls_from_bindir}"
  SATSTEREO_WLS_PLUGIN_FROM_LIBDIR="satstereo/libsatstereo_wls.so"
  SATSTEREO_WLS_PLUGIN_FROM_PYTHON="${wls_from_python}"
  SATSTEREO_WLS_PLUGIN_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/satstereo/libsatstereo_wls.so"
  SATSTEREO_WLS_PLUGIN_BUILT="$<TARGET_FILE:satstereo_wls>")
add_dependencies(${SATSTEREO_COMPILE_TARGET_sgm} satstereo_wls)
