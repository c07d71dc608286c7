add_executable(satstereo
  main.cc
  cli_support.cc
  completion.cc
  command.cc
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
  status_command.cc
  pairs_command.cc
  rectify_command.cc
  renamed_flags.cc
  synth_command.cc)
target_link_libraries(satstereo PRIVATE GDAL::GDAL opencv_core satstereo::core satstereo::rpc satstereo::io satstereo::sgm satstereo::synth satstereo::rectify satstereo::eval satstereo::mvs satstereo::pipeline OpenMP::OpenMP_CXX CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS satstereo EXPORT SatStereoTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The man page (with help2man), the bash completion and the configuration's JSON Schema, made from the
# built CLI (cmake/MakeCliDocs.cmake) and installed where Debian's man, bash-completion and editors
# look for them.
find_program(SATSTEREO_HELP2MAN help2man)
set(cli_docs "${CMAKE_CURRENT_BINARY_DIR}/docs")
set(cli_doc_files "${cli_docs}/satstereo.bash" "${cli_docs}/config.schema.json")
if(SATSTEREO_HELP2MAN)
  list(APPEND cli_doc_files "${cli_docs}/satstereo.1.gz")
else()
  message(WARNING "help2man not found: no man page (scripts/bootstrap.sh installs it)")
endif()
add_custom_command(OUTPUT ${cli_doc_files}
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:satstereo> -DOUT=${cli_docs} -DHELP2MAN=${SATSTEREO_HELP2MAN}
          -P ${PROJECT_SOURCE_DIR}/cmake/MakeCliDocs.cmake
  DEPENDS satstereo ${PROJECT_SOURCE_DIR}/cmake/MakeCliDocs.cmake
  COMMENT "satstereo's man page, bash completion and configuration schema")
add_custom_target(satstereo_cli_docs ALL DEPENDS ${cli_doc_files})
install(FILES "${cli_docs}/satstereo.bash" DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME satstereo)
install(FILES "${cli_docs}/config.schema.json" DESTINATION ${CMAKE_INSTALL_DATADIR}/satstereo)
if(SATSTEREO_HELP2MAN)
  install(FILES "${cli_docs}/satstereo.1.gz" DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
