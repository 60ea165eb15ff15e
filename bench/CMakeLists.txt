find_package(benchmark REQUIRED)

# Benchmarks are registered with CTest under the label "bench" and are not part
# of the test preset:  cmake --workflow --preset bench   (or ctest --preset bench)
function(sfd_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE sfd::sfd benchmark::benchmark sfd_warnings ${ARGN})
  add_test(NAME bench.${name} COMMAND ${name} --benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
  set_tests_properties(bench.${name} PROPERTIES LABELS bench)
endfunction()

sfd_benchmark(observer_step)
sfd_benchmark(indices)
if(TARGET sfd::design)
  sfd_benchmark(design sfd::design)
endif()
