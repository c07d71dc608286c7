satstereo_add_module(eval
  SOURCES
    src/dsm_metrics.cc
    src/stereo_metrics.cc
  PUBLIC_DEPS satstereo::core
  PRIVATE_DEPS satstereo::io)
