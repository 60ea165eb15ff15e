find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(sfd_tests
  main.cpp test_support.cpp
  alarms.test.cpp alarm_events.test.cpp false_rate_bound.test.cpp any_nonlinearity.test.cpp backlash.test.cpp dead_zone.test.cpp saturation.test.cpp tanh_saturation.test.cpp prandtl_ishlinskii.test.cpp batch_residual.test.cpp error_dynamics.test.cpp noise.test.cpp observer.test.cpp recentred_observer.test.cpp
  plant.test.cpp zero_assignment.test.cpp frequency_response.test.cpp indices.test.cpp level_set.test.cpp spectrum.test.cpp
  band_extremum.test.cpp circle_poles.test.cpp box_sum_distribution.test.cpp detection_objective.test.cpp parallel_for.test.cpp stability.test.cpp threshold.test.cpp evaluation.test.cpp discretize.test.cpp pole_placement.test.cpp residual_filter.test.cpp pole_zero_residual.test.cpp detection_gradient.test.cpp hostile.test.cpp design/nlopt_driver.test.cpp design/observer_design.test.cpp design/detection_design.test.cpp design/nonsmooth_bfgs.test.cpp design/real_plants.test.cpp index_gradient.test.cpp multi_output_residual.test.cpp
  app/calibration.test.cpp app/config.test.cpp app/design_setup.test.cpp app/monte_carlo.test.cpp app/onsets.test.cpp app/recorded.test.cpp app/plots.test.cpp app/simulation.test.cpp app/svg.test.cpp app/event_text.test.cpp app/output_scales.test.cpp)
target_link_libraries(sfd_tests PRIVATE sfd::sfd sfd::design sfd::app Catch2::Catch2 sfd_warnings)
# Lets the allocation tests forbid Eigen's heap use at run time.
target_compile_definitions(sfd_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Eigen's assertions (bounds, sizes, the malloc guard) stay on in the tests, also in Release.
target_compile_options(sfd_tests PRIVATE -UNDEBUG)
# The library's headers are parsed once for the whole suite, and the test files
# are compiled in a few batches, so that the inline code they share is compiled
# a few times instead of once per file (the build's largest cost).
target_precompile_headers(sfd_tests PRIVATE <catch2/catch.hpp> <sfd/sfd.hpp> "${CMAKE_CURRENT_SOURCE_DIR}/hamiltonian_hinf.hpp"
  <sfd/design/detection_design.hpp> <sfd_app/config.hpp> <sfd_app/simulation.hpp>)
# Catch's main needs no optimisation, and is its largest file.
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON COMPILE_OPTIONS -O0)
set_target_properties(sfd_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 13)
# Alone: batched with the app tests, GCC 12 reports a -Wnonnull false positive inside
# std::vector<double>'s assignment (no frame of ours; the file alone compiles clean).
set_source_files_properties(design/real_plants.test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# A CTest name that matches no test case (CTest's discovery splits names at
# ';') fails instead of passing silently; so does a case without assertions
# (one run of them all: this Catch2 takes one --warn a run).
catch_discover_tests(sfd_tests EXTRA_ARGS --warn NoTests)
add_test(NAME tests.every_case_asserts COMMAND sfd_tests --warn NoAssertions)
set_tests_properties(tests.every_case_asserts PROPERTIES COST 1000)  # the longest: start it first

add_subdirectory(cli)
add_subdirectory(firmware)

# The Python package (python/tests), one CTest test per file so that they run
# in parallel; the timing test runs alone.
if(SFD_PYTHON)
  set(python_env "PYTHONPATH=${SFD_PYTHON_PATH}" "SFD_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "SFD_BIN_DIR=$<TARGET_FILE_DIR:sfd-simulate>" "PYTHONDONTWRITEBYTECODE=1")
  file(GLOB python_tests RELATIVE ${PROJECT_SOURCE_DIR}/python/tests ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  foreach(t ${python_tests})
    string(REGEX REPLACE "^test_(.*)\\.py$" "\\1" name ${t})
    add_test(NAME python.${name}
      COMMAND ${SFD_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not serial" ${t}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${python_env}")
  endforeach()
  add_test(NAME python.timing
    COMMAND ${SFD_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider -m serial .
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.timing PROPERTIES ENVIRONMENT "${python_env}" RUN_SERIAL ON)
endif()

if(SFD_INSTALL)
# Packaging: install sfd into a scratch prefix, then configure, build and run a
# consumer project (the README's example) against it with find_package(sfd).
set(SFD_TEST_PREFIX ${CMAKE_CURRENT_BINARY_DIR}/install-prefix)
add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${SFD_TEST_PREFIX})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP sfd_installed)
add_test(NAME package.find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-build
    -DPREFIX=${SFD_TEST_PREFIX}
    -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(package.find_package PROPERTIES FIXTURES_REQUIRED sfd_installed)
endif()

# The README's test command is the one CI runs.
add_test(NAME readme.ci_command
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DCI=${PROJECT_SOURCE_DIR}/.ci/run
    -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_ci_command.cmake)

# The core headers never need NLopt: only sfd/design/ may include it.
add_test(NAME core.no_nlopt COMMAND ${CMAKE_COMMAND} -DINCLUDE=${PROJECT_SOURCE_DIR}/include/sfd
  -P ${CMAKE_CURRENT_SOURCE_DIR}/core_no_nlopt.cmake)

# Every header stands alone: one translation unit per header, including only it
# (twice: include guards work). Checked with -fsyntax-only, which is all the check
# needs and about half the cost of compiling it.
if(SFD_CHECK_HEADERS)
  file(GLOB_RECURSE SFD_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/sfd/*.hpp)
  set(checked "")
  foreach(h ${SFD_HEADERS})
    string(MAKE_C_IDENTIFIER ${h} unit)
    set(file ${CMAKE_CURRENT_BINARY_DIR}/standalone/${unit}.cpp)
    set(stamp ${CMAKE_CURRENT_BINARY_DIR}/standalone/${unit}.checked)
    file(CONFIGURE OUTPUT ${file} CONTENT "#include <${h}>\n#include <${h}>  // and include guards work\n")
    add_custom_command(OUTPUT ${stamp}
      COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Werror
              -I${PROJECT_SOURCE_DIR}/include -isystem ${EIGEN3_INCLUDE_DIR} -MD -MT ${stamp} -MF ${stamp}.d ${file}
      COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
      DEPENDS ${file} DEPFILE ${stamp}.d
      COMMENT "Checking that ${h} stands alone" VERBATIM)
    list(APPEND checked ${stamp})
  endforeach()
  add_custom_target(sfd_standalone_headers ALL DEPENDS ${checked})
endif()

# The embedded subset builds without exceptions or RTTI (the firmware test does
# the same for Cortex-M when its toolchain is present).
add_library(sfd_no_exceptions OBJECT no_exceptions.cpp)
target_link_libraries(sfd_no_exceptions PRIVATE sfd::sfd sfd_warnings)
target_compile_options(sfd_no_exceptions PRIVATE -fno-exceptions -fno-rtti)

# Every documentation reference resolves inside the repository.
add_test(NAME docs.references COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/doc_references.cmake)

# The README's main-job output is what the main job prints (timings aside).
if(TARGET sfd-design)
  file(RELATIVE_PATH paper_out ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/paper)
  string(REPLACE "sfd-design;" "$<TARGET_FILE:sfd-design>;" paper_command "${SFD_PAPER_COMMAND}")
  add_test(NAME readme.main_job_output
    COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DNAME=paper -DSOURCE=${PROJECT_SOURCE_DIR}
      -DOUT=${paper_out} -DSHOWN=build/default/paper "-DCOMMAND=${paper_command}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_output.cmake)
  set_tests_properties(readme.main_job_output PROPERTIES LABELS main-job COST 900 TIMEOUT 600)
endif()

# The tutorial as a reader runs it: every command, every output as shown.
if(TARGET sfd-design)
  add_test(NAME docs.tutorial COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_doc.sh ${PROJECT_SOURCE_DIR}/docs/tutorial.md
    ${CMAKE_CURRENT_BINARY_DIR}/tutorial $<TARGET_FILE_DIR:sfd-design>)
  set_tests_properties(docs.tutorial PROPERTIES LABELS main-job COST 800 TIMEOUT 600)
endif()

# The JSON Schemas of docs/schema: the examples satisfy them, and schema and
# loader agree on a table of valid and invalid files (python3-jsonschema).
if(TARGET sfd-design)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  file(GLOB sfd_example_configs ${PROJECT_SOURCE_DIR}/examples/*.json)
  add_test(NAME schema.examples_and_loader COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema_check.py
    $<TARGET_FILE:sfd-simulate> $<TARGET_FILE:sfd-design> ${PROJECT_SOURCE_DIR}/docs/schema
    ${CMAKE_CURRENT_BINARY_DIR}/schema ${sfd_example_configs})
endif()

# sfd-analyze's figures against its own error dynamics, evaluated in plain Python.
if(TARGET sfd-analyze)
  add_test(NAME analyze.error_dynamics COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/analyze_check.py
    $<TARGET_FILE:sfd-analyze> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/analyze)
endif()

# --summary-json of every tool; Monte Carlo shards merged (sums redone in plain Python).
if(TARGET sfd-analyze)
  add_test(NAME summary.json_and_merge COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/summary_check.py
    $<TARGET_FILE_DIR:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/summary)
  set_tests_properties(summary.json_and_merge PROPERTIES TIMEOUT 600)
endif()

# From the field: calibration on healthy logs, recorded alarms without ground truth,
# the live monitor on pipes, files and signals, and the broker recipe (mosquitto).
if(TARGET sfd-monitor)
  add_test(NAME field.calibrate_and_monitor COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/field_check.py
    $<TARGET_FILE_DIR:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/field)
  set_tests_properties(field.calibrate_and_monitor PROPERTIES TIMEOUT 600)
endif()

# Eight processes writing the same outputs: complete files, no temporary left.
if(TARGET sfd-simulate)
  add_test(NAME outputs.eight_processes COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/concurrency_check.py
    $<TARGET_FILE:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/concurrency)
  set_tests_properties(outputs.eight_processes PROPERTIES TIMEOUT 600)
  # Standard output on a full disk, and the signals besides INT and TERM, during a write.
  add_test(NAME outputs.stdout_and_signals COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stdout_signals_check.py
    $<TARGET_FILE_DIR:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/stdout_signals)
  set_tests_properties(outputs.stdout_and_signals PROPERTIES TIMEOUT 600)
  # One command's outputs as one transaction: collisions refused before work, a failure changes no file.
  add_test(NAME outputs.one_transaction COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/transaction_check.py
    $<TARGET_FILE_DIR:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json ${CMAKE_CURRENT_BINARY_DIR}/transaction)
  set_tests_properties(outputs.one_transaction PROPERTIES TIMEOUT 600)
endif()

# Every plot the tools write, rendered to PNG (rsvg-convert, from librsvg2-bin).
if(TARGET sfd-design)
  find_program(SFD_RSVG_CONVERT rsvg-convert)
  add_test(NAME plots.render_png COMMAND ${CMAKE_COMMAND} -DSIMULATE=$<TARGET_FILE:sfd-simulate>
    -DDESIGN=$<TARGET_FILE:sfd-design> -DRSVG=${SFD_RSVG_CONVERT} -DCONFIG=${PROJECT_SOURCE_DIR}/examples/paper.json
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/render_plots -P ${CMAKE_CURRENT_SOURCE_DIR}/render_plots.cmake)
endif()
