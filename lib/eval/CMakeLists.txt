satstereo_add_module(eval
  SOURCES
    src/construction_site.cc
    src/dsm_metrics.cc
    src/loss_budget.cc
    src/report_json.cc
    src/semantic_tally.cc
    src/stereo_metrics.cc
    src/uncertainty_calibration.cc
    src/uncertainty_fit.cc
    src/visibility_maps.cc
  PUBLIC_DEPS satstereo::core satstereo::mvs nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io satstereo::draw satstereo::rectify OpenMP::OpenMP_CXX)
