satstereo_add_module(rpc
  SOURCES
    src/projection_fit.cc
    src/rpc_from_camera.cc
    src/rpc_kernels.cc
    src/rpc_kernels_reference.cc
    src/rpc_model.cc
    src/rpc_validation.cc
    src/rpc_validity.cc
  PUBLIC_DEPS satstereo::core satstereo::geo Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres OpenMP::OpenMP_CXX hwy::hwy)
# The batch kernels and their scalar references must round identically: no contraction of a * b + c
# into a fused multiply-add anywhere in the module (GCC contracts by default outside ISO C).
target_compile_options(${SATSTEREO_COMPILE_TARGET_rpc} PRIVATE -ffp-contract=off)
