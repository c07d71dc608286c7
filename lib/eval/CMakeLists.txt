satstereo_add_module(eval
  SOURCES
    src/dsm_metrics.cc
    src/report.cc
    src/semantic_tally.cc
    src/stereo_metrics.cc
  PUBLIC_DEPS satstereo::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io)
