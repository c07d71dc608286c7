satstereo_add_module(eval
  SOURCES
    src/stereo_metrics.cc
  PUBLIC_DEPS satstereo::core)
