# The firmware example: sfd's observer on a Cortex-M4F (QEMU's mps2-an386).
# Configure with the cross toolchain file and the folder holding the generated
# observer.hpp and samples.hpp:
#   cmake -S examples/firmware -B build/firmware -DCMAKE_TOOLCHAIN_FILE=examples/firmware/arm-none-eabi.cmake \
#         -DSFD_FIRMWARE_GENERATED=<folder>
cmake_minimum_required(VERSION 3.25)
project(sfd_firmware CXX)

set(SFD_FIRMWARE_GENERATED "" CACHE PATH "folder with the generated observer.hpp and samples.hpp")
set(SFD_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../include CACHE PATH "sfd's include folder")
set(EIGEN3_INCLUDE_DIR /usr/include/eigen3 CACHE PATH "Eigen 3.4 (header-only: the host's copy serves)")
if(NOT EXISTS ${SFD_FIRMWARE_GENERATED}/observer.hpp OR NOT EXISTS ${SFD_FIRMWARE_GENERATED}/samples.hpp)
  message(FATAL_ERROR "SFD_FIRMWARE_GENERATED must name a folder with observer.hpp (from sfd-embed) and samples.hpp")
endif()

add_executable(firmware.elf main.cpp startup.cpp)
set_target_properties(firmware.elf PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_include_directories(firmware.elf PRIVATE ${SFD_FIRMWARE_GENERATED} ${SFD_INCLUDE_DIR})
target_include_directories(firmware.elf SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
target_compile_definitions(firmware.elf PRIVATE NDEBUG EIGEN_NO_IO)
target_compile_options(firmware.elf PRIVATE -O2 -fno-exceptions -fno-rtti -ffunction-sections -fdata-sections
  -Wall -Wextra -Wpedantic)
target_link_options(firmware.elf PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/link.ld -nostartfiles --specs=nano.specs
  --specs=nosys.specs -Wl,--gc-sections -Wl,-Map=firmware.map)
set_target_properties(firmware.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/link.ld)
