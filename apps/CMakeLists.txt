find_package(CLI11 2 REQUIRED)

add_executable(sfd-simulate sfd_simulate.cpp)
target_link_libraries(sfd-simulate PRIVATE sfd::app CLI11::CLI11 sfd_warnings)

# The README's main job: the paper's example end to end.
add_custom_target(paper
  COMMAND sfd-simulate ${PROJECT_SOURCE_DIR}/examples/paper.json --out-dir ${PROJECT_BINARY_DIR}/paper
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  USES_TERMINAL
  COMMENT "The paper's example (Zhou & Tan 2015, SPEC §5): residuals and alarm rates")
