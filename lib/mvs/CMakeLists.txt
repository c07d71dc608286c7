# Multi-view stereo: pair selection, triangulation of rectified disparities, median fusion of heights
# and labels onto a UTM grid, and the DSM registration fusion's co-registration uses (eval scores with
# it too). The algorithms use rpc, geo and core; only fusion_files.cc and view_files.cc touch files (io).
satstereo_add_module(mvs
  SOURCES
    src/dsm_registration.cc
    src/fusion.cc
    src/flat_regions.cc
    src/fused_tile_file.cc
    src/fusion_files.cc
    src/height_uncertainty.cc
    src/label_consistency.cc
    src/pair_selection.cc
    src/pair_selection_json.cc
    src/point_cloud.cc
    src/point_cloud_file.cc
    src/rpc_intersection.cc
    src/triangulation.cc
    src/view_files.cc
    src/vertical_datum.cc
    src/view_geometry.cc
  PUBLIC_DEPS satstereo::core satstereo::geo satstereo::rpc Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io satstereo::draw OpenMP::OpenMP_CXX PROJ::proj)

# The height uncertainty model's coefficients (docs/uncertainty_model.json, written by its fit) compiled
# in as text: the file stays the one copy, and editing it reconfigures.
set(model_json "${PROJECT_SOURCE_DIR}/docs/uncertainty_model.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${model_json}")
file(READ "${model_json}" SATSTEREO_UNCERTAINTY_MODEL_JSON)
configure_file(src/uncertainty_model_data.cc.in "${CMAKE_CURRENT_BINARY_DIR}/generated/uncertainty_model_data.cc"
               @ONLY)
target_sources(${SATSTEREO_COMPILE_TARGET_mvs} PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated/uncertainty_model_data.cc")
