# A project outside sfd that uses it only through find_package, as a user would.
cmake_minimum_required(VERSION 3.25)
project(sfd_consumer LANGUAGES CXX)

find_package(sfd CONFIG REQUIRED)
add_executable(consumer ${EXAMPLE_SOURCE})
target_link_libraries(consumer PRIVATE sfd::sfd)

# The design component brings NLopt in; only this target needs it.
find_package(sfd CONFIG REQUIRED COMPONENTS design)
add_executable(design_consumer design_consumer.cpp)
target_link_libraries(design_consumer PRIVATE sfd::design)
