# The fuzz targets, each as NAME:LIBRARY (fuzz/fuzz_NAME.cc, linked with satstereo::LIBRARY); read by
# fuzz/CMakeLists.txt (libFuzzer builds) and tests/CMakeLists.txt (their regression inputs replayed).
set(SATSTEREO_FUZZ_TARGETS
  rpc_text:io
  nitf_metadata:mvs
  acquisition_time:io
  pipeline_config:pipeline
  rectification_json:rectify
  plan_json:pipeline
  point_cloud_file:mvs)
