find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(sfd_tests
  main.cpp test_support.cpp
  alarms.test.cpp backlash.test.cpp error_dynamics.test.cpp noise.test.cpp observer.test.cpp
  plant.test.cpp zero_assignment.test.cpp frequency_response.test.cpp indices.test.cpp spectrum.test.cpp
  box_sum_distribution.test.cpp detection.test.cpp pole_placement.test.cpp residual_filter.test.cpp hostile.test.cpp design/nlopt_driver.test.cpp design/observer_design.test.cpp design/detection_design.test.cpp
  app/config.test.cpp app/monte_carlo.test.cpp app/recorded.test.cpp app/simulation.test.cpp app/svg.test.cpp)
target_link_libraries(sfd_tests PRIVATE sfd::sfd sfd::design sfd::app Catch2::Catch2 sfd_warnings)
# Lets the allocation tests forbid Eigen's heap use at run time.
target_compile_definitions(sfd_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC SFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Eigen's assertions (bounds, sizes, the malloc guard) stay on in the tests, also in Release.
target_compile_options(sfd_tests PRIVATE -UNDEBUG)
# A CTest name that matches no test case (CTest's discovery splits names at
# ';') fails instead of passing silently; so does a case without assertions
# (one run of them all: this Catch2 takes one --warn a run).
catch_discover_tests(sfd_tests EXTRA_ARGS --warn NoTests)
add_test(NAME tests.every_case_asserts COMMAND sfd_tests --warn NoAssertions)
set_tests_properties(tests.every_case_asserts PROPERTIES COST 1000)  # the longest: start it first

add_subdirectory(cli)
add_subdirectory(firmware)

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

# The README's test command is the one CI runs.
add_test(NAME readme.ci_command
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DCI=${PROJECT_SOURCE_DIR}/.ci/run
    -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_ci_command.cmake)

# The core headers never need NLopt: only sfd/design/ may include it.
add_test(NAME core.no_nlopt COMMAND ${CMAKE_COMMAND} -DINCLUDE=${PROJECT_SOURCE_DIR}/include/sfd
  -P ${CMAKE_CURRENT_SOURCE_DIR}/core_no_nlopt.cmake)

# Every header stands alone: one translation unit per header, including only it.
file(GLOB_RECURSE SFD_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/sfd/*.hpp)
set(SFD_HEADER_UNITS "")
foreach(h ${SFD_HEADERS})
  string(MAKE_C_IDENTIFIER ${h} unit)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/standalone/${unit}.cpp)
  file(CONFIGURE OUTPUT ${file} CONTENT "#include <${h}>\n#include <${h}>  // and include guards work\n")
  list(APPEND SFD_HEADER_UNITS ${file})
endforeach()
add_library(sfd_standalone_headers OBJECT ${SFD_HEADER_UNITS})
target_link_libraries(sfd_standalone_headers PRIVATE sfd::design sfd_warnings)

# The embedded subset builds without exceptions or RTTI (the firmware test does
# the same for Cortex-M when its toolchain is present).
add_library(sfd_no_exceptions OBJECT no_exceptions.cpp)
target_link_libraries(sfd_no_exceptions PRIVATE sfd::sfd sfd_warnings)
target_compile_options(sfd_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
