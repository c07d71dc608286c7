# Script mode (cmake -P), run by the build after the CLI: the man page (help2man over every command's
# --help), the bash completion (satstereo --bash-completion) and the configuration's JSON Schema
# (satstereo config --schema), all made from the built CLI so that none drifts from it.
# -DCLI=<satstereo> -DOUT=<folder> [-DHELP2MAN=<help2man>]
file(MAKE_DIRECTORY "${OUT}")

function(run_cli output)
  execute_process(COMMAND "${CLI}" ${ARGN} OUTPUT_VARIABLE text RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "satstereo ${ARGN} failed (${rc}): ${err}")
  endif()
  string(REPLACE "${CLI}" "satstereo" text "${text}")  # CLI11's usage lines name argv[0]
  set(${output} "${text}" PARENT_SCOPE)
endfunction()

run_cli(completion --bash-completion)
file(WRITE "${OUT}/satstereo.bash" "${completion}")
run_cli(schema config --schema)
file(WRITE "${OUT}/config.schema.json" "${schema}")

# The subcommands a --help lists under "Subcommands:", two spaces in, one per line.
function(subcommands_of help output)
  set(names)
  string(REPLACE "\n" ";" lines "${help}")
  set(in_list FALSE)
  foreach(line IN LISTS lines)
    if(line MATCHES "^Subcommands:")
      set(in_list TRUE)
    elseif(in_list AND line MATCHES "^  ([a-z][a-z0-9-]*) ")
      list(APPEND names "${CMAKE_MATCH_1}")
    elseif(in_list AND NOT line MATCHES "^ ")
      set(in_list FALSE)
    endif()
  endforeach()
  set(${output} "${names}" PARENT_SCOPE)
endfunction()

# A help text as roff: verbatim, with roff's control characters escaped.
function(as_roff text output)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${output} "${text}" PARENT_SCOPE)
endfunction()

if(HELP2MAN)
  run_cli(top --help)
  subcommands_of("${top}" commands)
  set(include "[COMMANDS]\nEvery command with its options, as its --help prints them.\n")
  foreach(command IN LISTS commands)
    run_cli(help ${command} --help)
    as_roff("${help}" roff)
    string(APPEND include ".SS satstereo ${command}\n.nf\n${roff}\n.fi\n")
    subcommands_of("${help}" children)
    foreach(child IN LISTS children)
      run_cli(child_help ${command} ${child} --help)
      as_roff("${child_help}" roff)
      string(APPEND include ".SS satstereo ${command} ${child}\n.nf\n${roff}\n.fi\n")
    endforeach()
  endforeach()
  string(APPEND include "[EXIT STATUS]\n0 success, 1 internal error (a bug), 2 usage error, 3 invalid input, 4 missing RPC, "
                        "5 degenerate geometry, 6 no overlap, 7 numerical failure, 8 I/O (missing, unreadable, truncated or "
                        "corrupt file; unwritable output; disk full), 9 out of memory budget, 10 cancelled.\n"
                        "[SEE ALSO]\nThe README and docs/ of satstereo; satstereo config --markdown (the configuration's keys).\n")
  file(WRITE "${OUT}/include.h2m" "${include}")
  execute_process(COMMAND "${HELP2MAN}" --no-info --no-discard-stderr --section=1
                          "--name=digital surface models and label maps from satellite images with RPCs"
                          "--include=${OUT}/include.h2m" "--output=${OUT}/satstereo.1" "${CLI}"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "help2man failed (${rc}): ${err}")
  endif()
  # Gzipped as Debian installs man pages: at the best level, without a time stamp (gzip -9n).
  execute_process(COMMAND gzip -9nf "${OUT}/satstereo.1" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "gzip of satstereo.1 failed (${rc})")
  endif()
endif()
