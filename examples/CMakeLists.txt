# Examples are built and run by CTest so that they never rot.
add_executable(sfd-quickstart quickstart.cpp)
target_link_libraries(sfd-quickstart PRIVATE sfd::sfd sfd_warnings)
if(SFD_BUILD_TESTS)
  add_test(NAME example.quickstart COMMAND sfd-quickstart)
endif()
