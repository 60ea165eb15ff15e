# libFuzzer targets for what reads user input: the system description, gains
# files, CSV tables, recorded logs, Monte Carlo shards, the command lines, and the design path on
# small hostile plants. Built by the fuzz preset (Clang, ASan + UBSan); each is
# a CTest test that fuzzes for SFD_FUZZ_SECONDS from the corpus kept here.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SFD_BUILD_FUZZERS needs Clang for libFuzzer: cmake --workflow --preset fuzz")
endif()
set(SFD_FUZZ_SECONDS 45 CACHE STRING "how long each fuzz test runs (a short run in CI; run a target by hand with -max_total_time for a deep search)")

function(sfd_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE sfd::app sfd_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(found ${CMAKE_CURRENT_BINARY_DIR}/${name}-corpus)  # new inputs go here, the kept corpus stays read-only
  file(MAKE_DIRECTORY ${found})
  add_test(NAME fuzz.${name}
    COMMAND ${name} -max_total_time=${SFD_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

sfd_fuzzer(fuzz_config)
sfd_fuzzer(fuzz_gains)
sfd_fuzzer(fuzz_csv)
sfd_fuzzer(fuzz_arguments)
sfd_fuzzer(fuzz_recorded)
target_compile_definitions(fuzz_recorded PRIVATE SFD_PAPER_JSON="${PROJECT_SOURCE_DIR}/examples/paper.json")
sfd_fuzzer(fuzz_shard)
target_compile_definitions(fuzz_shard PRIVATE SFD_SHARD_JSON="${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_shard/paper_seeds_1_2.json")
if(TARGET sfd::design)
  sfd_fuzzer(fuzz_design)
  target_link_libraries(fuzz_design PRIVATE sfd::design)
endif()
