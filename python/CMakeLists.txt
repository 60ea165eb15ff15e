# The Python package sfd: the native module sfd._sfd (nanobind) over the same
# headers as the tools, and the pure-Python half in python/sfd. Built by the
# default preset for the tests (into <build>/python, importable with that on
# PYTHONPATH) and by `pip install .` (scikit-build-core, pyproject.toml).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir OUTPUT_VARIABLE nanobind_ROOT
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_found)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "SFD_PYTHON: ${Python_EXECUTABLE} has no nanobind; run scripts/bootstrap tests "
                      "(it makes .venv with python/requirements.txt), or pip install nanobind")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_sfd NB_STATIC NOMINSIZE
  src/module.cpp src/bind_analysis.cpp src/bind_simulation.cpp src/bind_design.cpp)
target_link_libraries(_sfd PRIVATE sfd::sfd sfd::design sfd::app)
target_compile_options(_sfd PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${SFD_WERROR}>:-Werror>)
target_compile_definitions(_sfd PRIVATE SFD_VERSION="${PROJECT_VERSION}")

# The package as Python sees it, in the build tree: the pure-Python files
# copied beside the module, and the stubs of the module generated from it.
set(SFD_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/sfd)
set_target_properties(_sfd PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SFD_PYTHON_DIR})
file(GLOB SFD_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sfd/*.py ${CMAKE_CURRENT_SOURCE_DIR}/sfd/py.typed)
set(copied "")
foreach(f ${SFD_PYTHON_SOURCES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SFD_PYTHON_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${SFD_PYTHON_DIR}/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND copied ${SFD_PYTHON_DIR}/${name})
endforeach()
add_custom_target(sfd_python_sources ALL DEPENDS ${copied})
nanobind_add_stub(_sfd_stub MODULE sfd._sfd OUTPUT ${SFD_PYTHON_DIR}/_sfd.pyi
                  PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} DEPENDS _sfd sfd_python_sources)
set(SFD_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

# pip install: the module and its stubs into the package (the .py files come
# from python/sfd through pyproject.toml's wheel.packages).
install(TARGETS _sfd LIBRARY DESTINATION sfd COMPONENT python)
install(FILES ${SFD_PYTHON_DIR}/_sfd.pyi DESTINATION sfd COMPONENT python)
set(SFD_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
