satstereo_add_module(geo
  SOURCES
    src/crs.cc
    src/geoid.cc
    src/local_enu_frame.cc
    src/local_inverse_projection.cc
    src/local_map_projection.cc
    src/proj_context.cc
    src/projected_crs.cc
    src/utm.cc
  PUBLIC_DEPS satstereo::core
  PRIVATE_DEPS GeographicLib::GeographicLib PROJ::proj Eigen3::Eigen)
