cmake_minimum_required(VERSION 3.25)
project(sfd VERSION 0.1.0 DESCRIPTION "Robust fault detection for sandwich systems with backlash" LANGUAGES CXX)

# Tests, apps, benchmarks and install rules are on by default only when sfd is
# the top project, so that add_subdirectory(sfd) stays cheap for consumers.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SFD_MAIN_PROJECT ON)
else()
  set(SFD_MAIN_PROJECT OFF)
endif()
option(SFD_BUILD_TESTS "Build the tests" ${SFD_MAIN_PROJECT})
option(SFD_BUILD_APPS "Build sfd-simulate and sfd-design" ${SFD_MAIN_PROJECT})
option(SFD_BUILD_BENCHMARKS "Build the benchmarks" ${SFD_MAIN_PROJECT})
option(SFD_BUILD_EXAMPLES "Build the examples" ${SFD_MAIN_PROJECT})
option(SFD_INSTALL "Generate install rules" ${SFD_MAIN_PROJECT})
option(SFD_WERROR "Treat warnings as errors in sfd's own targets" OFF)
option(SFD_CHECK_HEADERS "With the tests, check that every header compiles on its own" ON)
option(SFD_BUILD_FUZZERS "Build the libFuzzer targets (needs Clang; the fuzz preset)" OFF)
option(SFD_PYTHON "Build the Python module sfd (needs Python 3.9+ and nanobind; python/)" OFF)

include(GNUInstallDirs)

# Rebuilds of sfd itself go through ccache when it is installed; paths below the
# source tree are hashed relative to it, so another clone of sfd shares the cache.
option(SFD_USE_CCACHE "Compile sfd's own targets through ccache when it is found" ${SFD_MAIN_PROJECT})
find_program(SFD_CCACHE ccache)
if(SFD_USE_CCACHE AND SFD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${SFD_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The core: header-only, needs Eigen only.
add_library(sfd INTERFACE)
add_library(sfd::sfd ALIAS sfd)
target_include_directories(sfd INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sfd INTERFACE Eigen3::Eigen)
target_compile_features(sfd INTERFACE cxx_std_17)

# Gain design (docs/method.md §4.3): the only part that needs NLopt, behind its own target.
option(SFD_WITH_DESIGN "Provide sfd::design (needs NLopt)" ON)
if(SFD_WITH_DESIGN)
  find_package(NLopt 2.6 REQUIRED)
  find_package(Threads REQUIRED)
  # Compiled once over run-time sizes: the searches gain nothing from fixed
  # sizes, and every user of the design no longer compiles them again.
  add_library(sfd_design STATIC src/design/design_base.cpp src/design/detection_design.cpp
                                src/design/nlopt_driver.cpp src/design/nonsmooth_bfgs.cpp src/design/observer_design.cpp)
  add_library(sfd::design ALIAS sfd_design)
  # One unit: the four files share the heavy frequency-domain headers.
  set_target_properties(sfd_design PROPERTIES EXPORT_NAME design POSITION_INDEPENDENT_CODE ON UNITY_BUILD ON)
  target_link_libraries(sfd_design PUBLIC sfd PRIVATE ${NLOPT_LIBRARIES} Threads::Threads)  # NLopt::nlopt or NLopt::nlopt_cxx
  target_compile_options(sfd_design PRIVATE $<$<BOOL:${SFD_MAIN_PROJECT}>:-Wall -Wextra -Wpedantic $<$<BOOL:${SFD_WERROR}>:-Werror>>)
endif()

# Warnings for sfd's own tests, apps and benchmarks only; never for consumers.
add_library(sfd_warnings INTERFACE)
target_compile_options(sfd_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${SFD_WERROR}>:-Werror>)

if(SFD_BUILD_APPS OR SFD_BUILD_TESTS OR SFD_BUILD_FUZZERS OR SFD_PYTHON)
  add_subdirectory(src)
endif()
if(SFD_PYTHON)
  add_subdirectory(python)
endif()
if(SFD_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SFD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SFD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SFD_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(fuzz)
endif()
if(SFD_BUILD_BENCHMARKS)
  if(NOT SFD_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(bench)
endif()

if(SFD_INSTALL)
  include(CMakePackageConfigHelpers)
  set(SFD_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/sfd)
  install(TARGETS sfd EXPORT sfdTargets)
  install(DIRECTORY include/sfd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT sfdTargets NAMESPACE sfd:: DESTINATION ${SFD_CMAKE_DIR})
  if(SFD_WITH_DESIGN)
    install(TARGETS sfd_design EXPORT sfdDesignTargets)
    install(EXPORT sfdDesignTargets NAMESPACE sfd:: DESTINATION ${SFD_CMAKE_DIR})
  endif()
  configure_package_config_file(cmake/sfdConfig.cmake.in ${PROJECT_BINARY_DIR}/sfdConfig.cmake
                                INSTALL_DESTINATION ${SFD_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sfdConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sfdConfig.cmake ${PROJECT_BINARY_DIR}/sfdConfigVersion.cmake
          DESTINATION ${SFD_CMAKE_DIR})
  if(SFD_BUILD_APPS)
    install(TARGETS sfd-simulate sfd-design sfd-analyze sfd-embed sfd-discretize sfd-calibrate sfd-monitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
