# The stages composed: images -> pairs -> tiles x pairs (rectify, match, triangulate) -> fusion -> files.
satstereo_add_module(pipeline
  SOURCES
    src/pipeline.cc
    src/pipeline_config.cc
    src/preview.cc
  PUBLIC_DEPS satstereo::core satstereo::mvs satstereo::rectify satstereo::sgm nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io satstereo::geo OpenMP::OpenMP_CXX)
