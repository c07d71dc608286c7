satstereo_add_module(core
  SOURCES
    src/atomic_output.cc
    src/error.cc
    src/image.cc
    src/log.cc
    src/order_statistics.cc
    src/progress.cc)
