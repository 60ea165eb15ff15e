# Support code shared by the apps (and their tests): configuration, CSV, runs.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)

add_library(sfd_app STATIC arguments.cpp calibration.cpp config.cpp csv.cpp design_report.cpp event_text.cpp design_setup.cpp embedded_header.cpp fingerprint.cpp line_source.cpp log_reader.cpp monte_carlo.cpp onsets.cpp output_file.cpp plots.cpp progress.cpp recorded.cpp records.cpp simulation.cpp streaming_evaluation.cpp summary.cpp svg.cpp)
find_package(Threads REQUIRED)
target_link_libraries(sfd_app PRIVATE Threads::Threads)
add_library(sfd::app ALIAS sfd_app)
target_include_directories(sfd_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sfd_app PRIVATE SFD_VERSION="${PROJECT_VERSION}")
target_link_libraries(sfd_app PUBLIC sfd::sfd nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 sfd_warnings)
# The Python module links it into a shared object.
set_target_properties(sfd_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
