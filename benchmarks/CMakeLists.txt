# Google Benchmark microbenchmarks: speed is measured here, never inside a unit test.
# Run: build/benchmarks/rpc_bench [--benchmark_filter=...]; figures are in benchmarks/README.md.

get_filename_component(SATSTEREO_BENCH_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

function(satstereo_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc bench_support.cc)
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE SATSTEREO_DEFAULT_DATA_DIR="${SATSTEREO_BENCH_DATA_DIR}")
  if(SATSTEREO_BUILD_TESTS)
    # A smoke run keeps the benchmark working (and its built-in agreement checks honest); no timing
    # is asserted.
    # Under the sanitizers the sgm smoke run alone takes 220 - 260 s on 2 cores, and past 300 s when
    # another build shares the machine.
    set(timeout 300)
    if(SATSTEREO_SANITIZE)
      set(timeout 900)
    endif()
    add_test(NAME bench/${name} COMMAND ${name} --benchmark_min_time=0.01)
    set_tests_properties(bench/${name} PROPERTIES TIMEOUT ${timeout} LABELS bench)
  endif()
endfunction()

satstereo_add_benchmark(rpc_bench LIBS satstereo::rpc satstereo::io GDAL::GDAL OpenMP::OpenMP_CXX)
satstereo_add_benchmark(sgm_bench LIBS satstereo::sgm OpenMP::OpenMP_CXX opencv_core)
satstereo_add_benchmark(plan_bench LIBS satstereo::pipeline satstereo::synth satstereo::io satstereo::geo satstereo::rpc)
