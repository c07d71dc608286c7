# libFuzzer targets for every parser of outside input (scripts/fuzz.sh builds and runs them; the
# libraries are built with -fsanitize=fuzzer-no-link,address,undefined by SATSTEREO_FUZZ).
include(targets.cmake)
foreach(entry IN LISTS SATSTEREO_FUZZ_TARGETS)
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 library)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE satstereo::${library})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
