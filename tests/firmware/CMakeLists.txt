# The embedded proof: build the firmware example for a Cortex-M4F, run it under
# QEMU, compare its float residuals with double precision on the host.
if(NOT TARGET sfd-embed)
  return()
endif()
add_executable(firmware_reference firmware_reference.cpp)
target_link_libraries(firmware_reference PRIVATE sfd::app sfd_warnings)

add_test(NAME firmware.qemu
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/qemu
    -DSFD_EMBED=$<TARGET_FILE:sfd-embed>
    -DREFERENCE=$<TARGET_FILE:firmware_reference>
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
set_tests_properties(firmware.qemu PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 600)
