# One GoogleTest executable per test file, registered with ctest as <module>/<name>
# (tests/io/cog_test.cc -> "io/cog").

include(GoogleTest)

# Real third-party data (read-only) lives in ../shared/data beside the repository root;
# SATSTEREO_DATA_DIR in the environment overrides it at run time.
get_filename_component(SATSTEREO_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_library(satstereo_test_support STATIC test_support.cc)
target_include_directories(satstereo_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(satstereo_test_support PUBLIC GTest::gtest satstereo::core)
target_compile_definitions(satstereo_test_support PRIVATE
  SATSTEREO_DEFAULT_DATA_DIR="${SATSTEREO_DEFAULT_DATA_DIR}"
  SATSTEREO_CLI_PATH="$<TARGET_FILE:satstereo>")
add_dependencies(satstereo_test_support satstereo)

function(satstereo_add_test module name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${module}/${name}_test.cc)
  target_link_libraries(${target} PRIVATE satstereo_test_support GTest::gtest_main ${ARG_LIBS})
  add_test(NAME ${module}/${name} COMMAND ${target})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${module}/${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${module})
endfunction()

satstereo_add_test(core error)
satstereo_add_test(core image)
satstereo_add_test(core atomic_output)
satstereo_add_test(core progress)
satstereo_add_test(core log)
satstereo_add_test(core order_statistics)
satstereo_add_test(core streamed_median)
satstereo_add_test(core schema)
satstereo_add_test(core invocation)
satstereo_add_test(core concurrent_tasks)
satstereo_add_test(core loop_failure LIBS OpenMP::OpenMP_CXX)
satstereo_add_test(core message_text)

satstereo_add_test(geo local_enu_frame LIBS satstereo::geo)
satstereo_add_test(geo local_map_projection LIBS satstereo::geo)
satstereo_add_test(geo local_inverse_projection LIBS satstereo::geo)
satstereo_add_test(geo utm LIBS satstereo::geo)
satstereo_add_test(geo crs LIBS satstereo::geo)
satstereo_add_test(geo projected_crs LIBS satstereo::geo OpenMP::OpenMP_CXX)
satstereo_add_test(geo geoid LIBS satstereo::geo)

satstereo_add_test(io raster_dataset LIBS satstereo::io GDAL::GDAL)
satstereo_add_test(io image_metadata LIBS satstereo::io GDAL::GDAL)
satstereo_add_test(io geotiff_writer LIBS satstereo::io GDAL::GDAL)
satstereo_add_test(io png_writer LIBS satstereo::io)
satstereo_add_test(io ply_writer LIBS satstereo::io)
satstereo_add_test(io las_writer LIBS satstereo::io satstereo::geo nlohmann_json::nlohmann_json)
target_compile_definitions(test_io_las_writer PRIVATE SATSTEREO_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                      SATSTEREO_LAS_READER_DIR="${CMAKE_CURRENT_BINARY_DIR}/las_reader")
satstereo_add_test(io rpc_io LIBS satstereo::io GDAL::GDAL)
satstereo_add_test(io options_json LIBS satstereo::io nlohmann_json::nlohmann_json)

satstereo_add_test(apps stages_cli LIBS nlohmann_json::nlohmann_json)
satstereo_add_test(apps stages_engines_cli LIBS nlohmann_json::nlohmann_json)
satstereo_add_test(apps probe_cli LIBS satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(apps info LIBS satstereo::io GDAL::GDAL nlohmann_json::nlohmann_json)
satstereo_add_test(apps rpc_cli LIBS satstereo::rpc satstereo::io GDAL::GDAL nlohmann_json::nlohmann_json)
satstereo_add_test(apps match_cli LIBS satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(apps cli_help LIBS satstereo::pipeline)
satstereo_add_test(apps s2p_config_cli LIBS nlohmann_json::nlohmann_json)
satstereo_add_test(apps config_cli LIBS satstereo::pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(test_apps_config_cli PRIVATE SATSTEREO_README="${PROJECT_SOURCE_DIR}/README.md")

add_subdirectory(install)

satstereo_add_test(rpc rpc_model LIBS satstereo::rpc satstereo::io GDAL::GDAL OpenMP::OpenMP_CXX)
satstereo_add_test(rpc rpc_kernels LIBS satstereo::rpc satstereo::io hwy::hwy)
satstereo_add_test(rpc rpc_from_camera LIBS satstereo::rpc)
satstereo_add_test(rpc projection_fit LIBS satstereo::rpc satstereo::io)
satstereo_add_test(rpc rpc_validation LIBS satstereo::rpc satstereo::io)

satstereo_add_test(sgm sgm_kernels LIBS satstereo::sgm hwy::hwy)
satstereo_add_test(sgm range_kernels LIBS satstereo::sgm hwy::hwy)
satstereo_add_test(sgm search_ranges LIBS satstereo::sgm)
satstereo_add_test(sgm image_pyramid LIBS satstereo::sgm)
satstereo_add_test(sgm coarse_to_fine LIBS satstereo::sgm OpenMP::OpenMP_CXX)
satstereo_add_test(sgm sgm LIBS satstereo::sgm OpenMP::OpenMP_CXX)
satstereo_add_test(sgm disparity_median LIBS satstereo::sgm OpenMP::OpenMP_CXX)
satstereo_add_test(sgm intensity_step LIBS satstereo::sgm)
satstereo_add_test(sgm middlebury LIBS satstereo::sgm satstereo::io)
satstereo_add_test(sgm subpixel_shift LIBS satstereo::sgm satstereo::io)
satstereo_add_test(sgm wls LIBS satstereo::sgm satstereo::io)

satstereo_add_test(synth synth_geometry LIBS satstereo::synth)
satstereo_add_test(synth synth_dataset LIBS satstereo::synth satstereo::io satstereo::eval nlohmann_json::nlohmann_json)
satstereo_add_test(io nitf_writer LIBS satstereo::io satstereo::rpc)
satstereo_add_test(rectify rectification LIBS satstereo::rectify satstereo::synth satstereo::io)
satstereo_add_test(rectify match_heights LIBS satstereo::rectify)
satstereo_add_test(apps rectify_cli LIBS satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(apps pairs_cli LIBS satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(apps dsm_cli LIBS satstereo::io nlohmann_json::nlohmann_json satstereo::mvs satstereo::geo)
satstereo_add_test(eval stereo_metrics LIBS satstereo::eval satstereo::io)
satstereo_add_test(apps eval_cli LIBS satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(eval dsm_metrics LIBS satstereo::eval)
satstereo_add_test(eval uncertainty_calibration LIBS satstereo::eval)

satstereo_add_test(mvs pair_selection LIBS satstereo::mvs)
satstereo_add_test(mvs triangulation LIBS satstereo::mvs satstereo::io)
satstereo_add_test(mvs cloud_readers LIBS satstereo::mvs nlohmann_json::nlohmann_json)
satstereo_add_test(mvs vertical_datum LIBS satstereo::mvs satstereo::geo)
target_compile_definitions(test_mvs_cloud_readers PRIVATE SATSTEREO_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
satstereo_add_test(mvs fusion LIBS satstereo::mvs satstereo::eval satstereo::rectify satstereo::sgm satstereo::synth satstereo::io)
satstereo_add_test(mvs label_consistency LIBS satstereo::mvs)
satstereo_add_test(mvs change_fusion LIBS satstereo::mvs)
satstereo_add_test(mvs height_uncertainty LIBS satstereo::mvs)
satstereo_add_test(mvs flat_regions LIBS satstereo::mvs)
satstereo_add_test(mvs fused_tile_file LIBS satstereo::mvs)
satstereo_add_test(mvs point_cloud_file LIBS satstereo::mvs)
satstereo_add_test(pipeline pipeline_config LIBS satstereo::pipeline nlohmann_json::nlohmann_json)
satstereo_add_test(pipeline pipeline_hooks LIBS satstereo::pipeline satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(pipeline stages LIBS satstereo::pipeline satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(pipeline plan_heights LIBS satstereo::pipeline satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(pipeline run_lock LIBS satstereo::pipeline)
satstereo_add_test(pipeline preview LIBS satstereo::pipeline satstereo::io)
satstereo_add_test(pipeline s2p_config LIBS satstereo::pipeline nlohmann_json::nlohmann_json)
satstereo_add_test(pipeline threads LIBS satstereo::pipeline opencv_core OpenMP::OpenMP_CXX)

satstereo_add_test(e2e zy3 LIBS satstereo::pipeline satstereo::io nlohmann_json::nlohmann_json)
satstereo_add_test(e2e uncertainty_fit LIBS satstereo::pipeline satstereo::eval satstereo::io nlohmann_json::nlohmann_json
                   TIMEOUT 900)
# The longest test (about 6 min beside the others): started first, so that the others run beside it.
set_tests_properties(e2e/uncertainty_fit PROPERTIES COST 10000)

# The engines, for real: a single-node Slurm started by the test (skipped when it cannot start, unless CI=true).
add_test(NAME engines/slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/engines/slurm_test.sh $<TARGET_FILE:satstereo>
                                    ${PROJECT_SOURCE_DIR})
set_tests_properties(engines/slurm PROPERTIES TIMEOUT 600 LABELS engines SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
# The README's GNU Parallel and Slurm recipes as written, from an install prefix.
add_test(NAME engines/readme_recipes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/engines/readme_recipes_test.sh
                                             ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(engines/readme_recipes PROPERTIES TIMEOUT 600 LABELS engines SKIP_RETURN_CODE 77
                                                       RESOURCE_LOCK slurm)

# The fuzz targets replayed on their regression inputs (fuzz/regressions/NAME/: the hostile cases
# they were seeded with and every crash or hang a fuzzing run found), with an ordinary driver.
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)
foreach(entry IN LISTS SATSTEREO_FUZZ_TARGETS)
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 library)
  add_executable(fuzz_replay_${name} fuzz/replay_main.cc ${PROJECT_SOURCE_DIR}/fuzz/fuzz_${name}.cc)
  target_include_directories(fuzz_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  target_link_libraries(fuzz_replay_${name} PRIVATE satstereo::${library})
  add_test(NAME fuzz/${name} COMMAND fuzz_replay_${name} ${PROJECT_SOURCE_DIR}/fuzz/regressions/${name})
  set_tests_properties(fuzz/${name} PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()

# The Python module: the pytest suite (tests/python) with Debian's interpreter and this build's
# package, then the examples against an installed prefix (tests/examples/run_examples.cmake).
if(TARGET satstereo_python)
  add_test(NAME python/bindings
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SATSTEREO_PYTHONPATH} PYTHONDONTWRITEBYTECODE=1
            SATSTEREO_CLI=$<TARGET_FILE:satstereo>
            SATSTEREO_DATA_DIR=${SATSTEREO_DEFAULT_DATA_DIR}
            ${SATSTEREO_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python/bindings PROPERTIES TIMEOUT 900 LABELS python)
  add_test(NAME python/examples
    COMMAND ${CMAKE_COMMAND}
      -DSATSTEREO_BUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/examples_work
      -DDATA_DIR=${SATSTEREO_DEFAULT_DATA_DIR}
      -DPYTHON=${SATSTEREO_PYTHON}
      -DPYTHON_INSTALL_DIR=${SATSTEREO_PYTHON_INSTALL_DIR}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/run_examples.cmake)
  set_tests_properties(python/examples PROPERTIES TIMEOUT 600 LABELS python)
endif()
