# The Python module (docs/DESIGN.md): frfkit/ with the native _frfkit, built into the build tree's
# frfkit/ folder (so `python3 -c "import frfkit"` works from the build tree) and installed into
# Python's site directory. Built when Debian's Python 3 (python3-dev) and pybind11 (pybind11-dev)
# are found, and not under the sanitizers (an instrumented module cannot load into python3).
if(FRFKIT_SANITIZE)
  return()
endif()
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, whose numpy and pybind11 the module uses
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "frfkit: no Python module (needs python3-dev and pybind11-dev)")
  return()
endif()

set(FRFKIT_PYTHON_PACKAGE "${CMAKE_BINARY_DIR}/frfkit")
# NO_EXTRAS: no link-time optimisation, which would add a minute of serial linking to CI.
pybind11_add_module(_frfkit MODULE NO_EXTRAS src/frfkit_module.cpp)
target_link_libraries(_frfkit PRIVATE frfkit_cli)
set_target_properties(_frfkit PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${FRFKIT_PYTHON_PACKAGE}")

file(GLOB FRFKIT_PYTHON_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/frfkit/*.py")
foreach(file ${FRFKIT_PYTHON_FILES})
  get_filename_component(name "${file}" NAME)
  configure_file("${file}" "${FRFKIT_PYTHON_PACKAGE}/${name}" COPYONLY)
endforeach()

# Relative to the install prefix: under /usr/local, a folder on Debian's Python path.
set(FRFKIT_PYTHON_SITE "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where the Python package is installed, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS _frfkit LIBRARY DESTINATION "${FRFKIT_PYTHON_SITE}/frfkit")
install(FILES ${FRFKIT_PYTHON_FILES} DESTINATION "${FRFKIT_PYTHON_SITE}/frfkit")

if(FRFKIT_BUILD_TESTS)
  add_test(NAME Python.pytest
    COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests"
    WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
  set_tests_properties(Python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR};FRFKIT_CLI=$<TARGET_FILE:frfkit>;FRFKIT_ROOT=${PROJECT_SOURCE_DIR}"
    TIMEOUT 900)
endif()
