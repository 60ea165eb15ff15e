find_package(benchmark REQUIRED)

# Benchmarks are registered with CTest under the label "bench" and are neither
# built nor run by the test preset (they cost as much to compile as the tests):
#   cmake --workflow --preset bench   (builds the target "benchmarks", runs them)
add_custom_target(benchmarks)
#   sfd_benchmark(name [REPETITIONS n] libraries...): 3 repetitions unless told.
function(sfd_benchmark name)
  cmake_parse_arguments(B "" "REPETITIONS" "" ${ARGN})
  if(NOT B_REPETITIONS)
    set(B_REPETITIONS 3)
  endif()
  add_executable(${name} EXCLUDE_FROM_ALL ${name}.cpp)
  add_dependencies(benchmarks ${name})
  target_link_libraries(${name} PRIVATE sfd::sfd benchmark::benchmark sfd_warnings ${B_UNPARSED_ARGUMENTS})
  add_test(NAME bench.${name} COMMAND ${name} --benchmark_repetitions=${B_REPETITIONS}
    --benchmark_report_aggregates_only=true)
  set_tests_properties(bench.${name} PROPERTIES LABELS bench)
endfunction()

sfd_benchmark(observer_step)
sfd_benchmark(indices)
sfd_benchmark(detection)
if(TARGET sfd::app)
  sfd_benchmark(recorded sfd::app)
  target_compile_definitions(recorded PRIVATE SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sfd_benchmark(monte_carlo sfd::app)
  target_compile_definitions(monte_carlo PRIVATE SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sfd_benchmark(memory REPETITIONS 1 sfd::app)  # two long jobs, each run once
  target_compile_definitions(memory PRIVATE SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET sfd::design)
  sfd_benchmark(design sfd::design)
  # The random plants of the design tests, from one source.
  target_sources(design PRIVATE ${PROJECT_SOURCE_DIR}/tests/test_support.cpp)
  target_include_directories(design PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(design PRIVATE SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET sfd::app)
    sfd_benchmark(detection_design REPETITIONS 1 sfd::design sfd::app)
    target_compile_definitions(detection_design PRIVATE SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
# The field tools: calibration time, the monitor's rows/s and memory (bench/field.py), and
# its latency at 1 kHz measured in C (bench/monitor_latency.cpp; exit 3 above 100 us at p99).
if(TARGET sfd-monitor)
  add_executable(monitor_latency EXCLUDE_FROM_ALL monitor_latency.cpp)
  target_link_libraries(monitor_latency PRIVATE sfd_warnings)
  add_dependencies(benchmarks monitor_latency)
  add_test(NAME bench.monitor_latency COMMAND monitor_latency $<TARGET_FILE:sfd-monitor>
    ${PROJECT_SOURCE_DIR}/examples/paper.json)
  set_tests_properties(bench.monitor_latency PROPERTIES LABELS bench)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME bench.field COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/field.py
    $<TARGET_FILE_DIR:sfd-simulate> ${PROJECT_SOURCE_DIR}/examples/paper.json)
  set_tests_properties(bench.field PROPERTIES LABELS bench)
endif()
# The Python package against the tools it wraps (bench/python.py).
if(SFD_PYTHON AND TARGET sfd-simulate)
  add_test(NAME bench.python COMMAND ${SFD_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python.py
    $<TARGET_FILE_DIR:sfd-simulate>)
  set_tests_properties(bench.python PROPERTIES LABELS bench ENVIRONMENT "PYTHONPATH=${SFD_PYTHON_PATH}")
endif()
