cmake_minimum_required(VERSION 3.25)
# The README's program output is real: the block after the marker
# "<!-- output: NAME -->" is what COMMAND prints, run from SOURCE, with the
# build's output folder OUT shown as SHOWN and timings ("1.2 s") left out.
#   -DREADME=... -DNAME=... -DSOURCE=... -DOUT=... -DSHOWN=... -DCOMMAND=exe;arg;...
file(READ ${README} readme)
string(FIND "${readme}" "<!-- output: ${NAME} -->" at)
if(at EQUAL -1)
  message(FATAL_ERROR "README.md has no block marked <!-- output: ${NAME} -->")
endif()
string(SUBSTRING "${readme}" ${at} -1 rest)
string(REGEX MATCH "```\n([^`]*)```" _ "${rest}")
set(expected "${CMAKE_MATCH_1}")

execute_process(COMMAND ${COMMAND} WORKING_DIRECTORY ${SOURCE} RESULT_VARIABLE rc OUTPUT_VARIABLE actual ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the command exited with ${rc}:\n${err}")
endif()
string(REPLACE "${OUT}/" "${SHOWN}/" actual "${actual}")

function(without_timings var)
  string(REGEX REPLACE "[0-9]+\\.[0-9]+ s([,;) \n])" "<time> s\\1" text "${${var}}")
  set(${var} "${text}" PARENT_SCOPE)
endfunction()
without_timings(expected)
without_timings(actual)
if(NOT actual STREQUAL expected)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_${NAME}.expected "${expected}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_${NAME}.actual "${actual}")
  message(FATAL_ERROR "README.md's block '${NAME}' differs from the program's output (timings aside):\n"
                      "--- README\n${expected}--- program\n${actual}")
endif()
message(STATUS "README block '${NAME}' matches the program's output")
