# What the install tests' scripts share (included by run_consumer.cmake and run_deb.cmake).

# Runs a command; stops the script with its output when it fails. Its stdout is in ${last_output}.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "command failed (${status}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
