# The stages of a run and their composition: plan -> jobs (rectify, match, triangulate) -> fusion
# tiles -> finish (mosaics, cloud, preview, report), each with files as its contract.
satstereo_add_module(pipeline
  SOURCES
    src/dense_heights.cc
    src/finish.cc
    src/fusion_run.cc
    src/ground_windows.cc
    src/input_fingerprint.cc
    src/job.cc
    src/job_json.cc
    src/match_files.cc
    src/pipeline.cc
    src/pipeline_config.cc
    src/pipeline_config_json.cc
    src/plan.cc
    src/plan_json.cc
    src/preview.cc
    src/report.cc
    src/run_lock.cc
    src/run_estimate.cc
    src/run_status.cc
    src/run_inputs.cc
    src/s2p_config.cc
    src/schedule.cc
    src/threads.cc
    src/work_item.cc
  PUBLIC_DEPS satstereo::core satstereo::mvs satstereo::rectify satstereo::sgm nlohmann_json::nlohmann_json
  PRIVATE_DEPS satstereo::io satstereo::draw satstereo::geo satstereo::rpc opencv_core OpenMP::OpenMP_CXX)
