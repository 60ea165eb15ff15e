find_package(nlohmann_json 3 REQUIRED)

add_executable(sfd-simulate sfd_simulate.cpp)
target_link_libraries(sfd-simulate PRIVATE sfd::app sfd_warnings)

add_executable(sfd-embed sfd_embed.cpp)
target_link_libraries(sfd-embed PRIVATE sfd::app sfd_warnings)

add_executable(sfd-discretize sfd_discretize.cpp)
target_link_libraries(sfd-discretize PRIVATE sfd::app sfd_warnings)

add_executable(sfd-analyze sfd_analyze.cpp)
target_link_libraries(sfd-analyze PRIVATE sfd::app sfd_warnings)

add_executable(sfd-calibrate sfd_calibrate.cpp)
target_link_libraries(sfd-calibrate PRIVATE sfd::app sfd_warnings)

add_executable(sfd-monitor sfd_monitor.cpp)
target_link_libraries(sfd-monitor PRIVATE sfd::app sfd_warnings)

add_executable(sfd-design sfd_design.cpp)
target_link_libraries(sfd-design PRIVATE sfd::app sfd::design nlohmann_json::nlohmann_json sfd_warnings)

# The README's main job, the paper's example end to end: identify the
# disturbance frequencies, design for J, then for detection, and evaluate every
# observer on noise seeds and a shifted scenario the design never saw. Paths are
# relative to the source tree, as the README shows them.
file(RELATIVE_PATH PAPER_OUT ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/paper)
set(SFD_PAPER_COMMAND sfd-design examples/paper.json --objective detection -o ${PAPER_OUT}/detection.json
    CACHE INTERNAL "the main job's command line, run from the source tree")
add_custom_target(paper
  COMMAND ${SFD_PAPER_COMMAND}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  USES_TERMINAL
  COMMENT "The paper's example (Zhou & Tan 2015, docs/method.md §5): design, then rates on unseen seeds and scenarios")
