satstereo_add_module(rpc
  SOURCES
    src/projection_fit.cc
    src/rpc_model.cc
    src/rpc_validation.cc
  PUBLIC_DEPS satstereo::core satstereo::geo Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres OpenMP::OpenMP_CXX)
