add_executable(satstereo
  main.cc
  cli_support.cc
  command_group.cc
  config_command.cc
  info_command.cc
  match_command.cc
  point_input.cc
  rpc_command.cc
  rpc_check_command.cc
  rpc_fit_command.cc
  rpc_points_command.cc
  eval_command.cc
  dsm_command.cc
  run_options.cc
  stage_commands.cc
  pairs_command.cc
  rectify_command.cc
  synth_command.cc)
target_link_libraries(satstereo PRIVATE GDAL::GDAL opencv_core satstereo::core satstereo::rpc satstereo::io satstereo::sgm satstereo::synth satstereo::rectify satstereo::eval satstereo::mvs satstereo::pipeline OpenMP::OpenMP_CXX CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS satstereo EXPORT SatStereoTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
