satstereo_add_module(sgm
  SOURCES
    src/disparity_median.cc
    src/eight_bit.cc
    src/intensity_step.cc
    src/opencv_sgbm.cc
    src/sgm.cc
    src/subpixel_refinement.cc
    src/wls_filter.cc
    src/sgm_kernels.cc
    src/sgm_kernels_reference.cc
  PUBLIC_DEPS satstereo::core
  PRIVATE_DEPS hwy::hwy OpenMP::OpenMP_CXX opencv_core opencv_calib3d opencv_ximgproc)
