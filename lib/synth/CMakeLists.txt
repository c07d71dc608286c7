satstereo_add_module(synth
  SOURCES
    src/dataset.cc
    src/ground_map.cc
    src/pushbroom_camera.cc
    src/render.cc
    src/scene.cc
    src/solar_position.cc
    src/visibility.cc
  PUBLIC_DEPS satstereo::core satstereo::geo satstereo::rpc satstereo::io Eigen3::Eigen
  PRIVATE_DEPS OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
