find_package(nlohmann_json 3 REQUIRED)

add_executable(sfd-simulate sfd_simulate.cpp)
target_link_libraries(sfd-simulate PRIVATE sfd::app sfd_warnings)

add_executable(sfd-embed sfd_embed.cpp)
target_link_libraries(sfd-embed PRIVATE sfd::app sfd_warnings)

add_executable(sfd-design sfd_design.cpp)
target_link_libraries(sfd-design PRIVATE sfd::app sfd::design nlohmann_json::nlohmann_json sfd_warnings)

# The README's main job, the paper's example end to end: identify the
# disturbance frequencies, design, then simulate both fault types with the
# designed observer, the paper's gains and the conventional observer.
set(PAPER_OUT ${PROJECT_BINARY_DIR}/paper)
add_custom_target(paper
  COMMAND sfd-design ${PROJECT_SOURCE_DIR}/examples/paper.json -o ${PAPER_OUT}/designed.json
  COMMAND sfd-simulate ${PROJECT_SOURCE_DIR}/examples/paper.json --observer designed=${PAPER_OUT}/designed.json
          --out-dir ${PAPER_OUT}
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  USES_TERMINAL
  COMMENT "The paper's example (Zhou & Tan 2015, SPEC §5): design, residuals and alarm rates")

# Issue 6's table: the detection-oriented design of the paper's example, trained
# on the rates expected over the output noise (no seed), evaluated on seeds 1-20
# and on a shifted scenario it never saw.
add_custom_target(paper-detection
  COMMAND sfd-design ${PROJECT_SOURCE_DIR}/examples/paper.json --objective detection -o ${PAPER_OUT}/detection.json
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  USES_TERMINAL
  COMMENT "The paper's example with the detection objective: design, then rates on unseen seeds and scenarios")
