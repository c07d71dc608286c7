satstereo_add_module(core
  SOURCES
    src/atomic_output.cc
    src/error.cc
    src/image.cc
    src/log.cc
    src/progress.cc)
