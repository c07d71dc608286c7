satstereo_add_module(eval
  SOURCES
    src/dsm_metrics.cc
    src/loss_budget.cc
    src/report_json.cc
    src/semantic_tally.cc
    src/stereo_metrics.cc
    src/visibility_maps.cc
  PUBLIC_DEPS satstereo::core satstereo::mvs nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io satstereo::draw satstereo::rectify OpenMP::OpenMP_CXX)
