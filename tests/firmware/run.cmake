# firmware.qemu: sfd-embed writes the paper's observer as a header, the host
# reference writes the samples, the cross toolchain builds examples/firmware,
# QEMU (mps2-an386, Cortex-M4F) runs it, and the host checks every residual
# against a float-rounding bound, the link map for heap/exception symbols, and
# counts instructions per sample. Skipped, saying so, without the toolchain.

find_program(ARM_GXX arm-none-eabi-g++)
find_program(ARM_NM arm-none-eabi-nm)
find_program(ARM_SIZE arm-none-eabi-size)
find_program(QEMU qemu-system-arm)
if(NOT ARM_GXX OR NOT ARM_NM OR NOT ARM_SIZE OR NOT QEMU)
  message("SKIPPED: needs arm-none-eabi-g++ (gcc-arm-none-eabi, libnewlib-arm-none-eabi, "
          "libstdc++-arm-none-eabi-newlib) and qemu-system-arm; scripts/bootstrap installs them")
  return()
endif()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/generated)
set(CONFIG ${SOURCE_DIR}/examples/paper.json)
run("sfd-embed" ${SFD_EMBED} ${CONFIG} --observer paper -o ${WORK}/generated/observer.hpp)
run("samples" ${REFERENCE} samples configured ${CONFIG} 600 ${WORK}/generated/samples.hpp)
run("firmware configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/firmware -B ${WORK}/build -G ${GENERATOR}
    -DCMAKE_TOOLCHAIN_FILE=${SOURCE_DIR}/examples/firmware/arm-none-eabi.cmake
    -DSFD_FIRMWARE_GENERATED=${WORK}/generated)
run("firmware build" ${CMAKE_COMMAND} --build ${WORK}/build)
set(ELF ${WORK}/build/firmware.elf)
run("size" ${ARM_SIZE} ${ELF})
message("${last_output}")
execute_process(COMMAND ${ARM_NM} -S ${ELF} OUTPUT_FILE ${WORK}/nm.txt RESULT_VARIABLE rc)

# Semihosting text arrives on QEMU's stderr. One run plain, one traced with one
# instruction per translation block, so each trace line is one executed instruction.
set(QEMU_ARGS -M mps2-an386 -nographic -monitor none -serial none -semihosting-config enable=on,target=native
    -kernel ${ELF})
execute_process(COMMAND ${QEMU} ${QEMU_ARGS} TIMEOUT 120 RESULT_VARIABLE rc OUTPUT_QUIET ERROR_FILE ${WORK}/firmware.out)
if(NOT rc EQUAL 0)
  file(READ ${WORK}/firmware.out text)
  message(FATAL_ERROR "the firmware failed under QEMU (${rc}):\n${text}")
endif()
execute_process(COMMAND ${QEMU} ${QEMU_ARGS} -singlestep -d exec,nochain -D ${WORK}/trace.log TIMEOUT 300
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the traced QEMU run failed (${rc})")
endif()

run("check" ${REFERENCE} check configured ${CONFIG} 600 paper ${WORK}/firmware.out ${WORK}/nm.txt ${WORK}/trace.log)
message("${last_output}")
file(REMOVE ${WORK}/trace.log)  # ~90 MB

# The check can fail: one residual moved by 1e-3 (above the bound) must be caught.
file(READ ${WORK}/firmware.out text)
string(REGEX MATCH "\nr 450 ([0-9a-f]+)\n" line "${text}")
if(NOT line)
  message(FATAL_ERROR "no residual 450 in the firmware output")
endif()
string(REPLACE "${line}" "\nr 450 3f000000\n" text "${text}")  # 0.5 instead of ~0.02
file(WRITE ${WORK}/corrupted.out "${text}")
execute_process(COMMAND ${REFERENCE} check configured ${CONFIG} 600 paper ${WORK}/corrupted.out RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "FAIL: residual 450")
  message(FATAL_ERROR "a corrupted residual was not caught:\n${out}")
endif()

# Two more cases on the target, each built and run like the first and checked
# against double precision: `variant(NAME CONFIG OBSERVER NONLINEARITY COUNT)`.
function(variant name config observer nonlinearity count)
  set(dir ${WORK}/${name})
  file(MAKE_DIRECTORY ${dir}/generated)
  run("sfd-embed (${name})" ${SFD_EMBED} ${config} --observer ${observer} -o ${dir}/generated/observer.hpp)
  message("${last_output}")
  run("samples (${name})" ${REFERENCE} samples ${nonlinearity} ${config} ${count} ${dir}/generated/samples.hpp)
  run("firmware configure (${name})" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/firmware -B ${dir}/build
      -G ${GENERATOR} -DCMAKE_TOOLCHAIN_FILE=${SOURCE_DIR}/examples/firmware/arm-none-eabi.cmake
      -DSFD_FIRMWARE_GENERATED=${dir}/generated)
  run("firmware build (${name})" ${CMAKE_COMMAND} --build ${dir}/build)
  set(elf ${dir}/build/firmware.elf)
  execute_process(COMMAND ${ARM_NM} -S ${elf} OUTPUT_FILE ${dir}/nm.txt RESULT_VARIABLE rc)
  execute_process(COMMAND ${QEMU} -M mps2-an386 -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native -kernel ${elf} TIMEOUT 120 RESULT_VARIABLE rc OUTPUT_QUIET
    ERROR_FILE ${dir}/firmware.out)
  if(NOT rc EQUAL 0)
    file(READ ${dir}/firmware.out text)
    message(FATAL_ERROR "the ${name} firmware failed under QEMU (${rc}):\n${text}")
  endif()
  run("check (${name})" ${REFERENCE} check ${nonlinearity} ${config} ${count} ${observer} ${dir}/firmware.out)
  message("${last_output}")
  file(STRINGS ${dir}/nm.txt linked REGEX " (malloc|_Znwj|__cxa_throw)$")
  if(linked)
    message(FATAL_ERROR "the ${name} firmware links heap or exception code: ${linked}")
  endif()
endfunction()

# Another nonlinearity on the target: the same observer with the plant's backlash replaced
# by a three-play Prandtl–Ishlinskii hysteresis of fixed size (float, no heap).
variant(hysteresis ${CONFIG} paper prandtl_ishlinskii 600)
# A drifting output: a second block with a pole at z = 1 run off at constant mean speed,
# |y| up to ~1000 thresholds; the header re-centres along the free direction.
variant(integrator ${SOURCE_DIR}/tests/firmware/integrator.json designed configured 2000)
