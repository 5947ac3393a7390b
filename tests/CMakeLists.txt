find_package(GTest REQUIRED)
include(GoogleTest)

# A small external plant program for the docs/FORMATS.md §9 protocol tests.
add_executable(test_plant_program test_plant_program.cpp)
target_link_libraries(test_plant_program PRIVATE frfkit::frf frfkit_warnings)

file(GLOB FRF_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
# The batch tests read results back with the command line's own reader (apps/batch_results.hpp).
add_executable(frfkit_tests ${FRF_TESTS} ${PROJECT_SOURCE_DIR}/apps/batch_manifest.cpp
  ${PROJECT_SOURCE_DIR}/apps/batch_results.cpp)
target_link_libraries(frfkit_tests PRIVATE frfkit::frf frfkit::match GTest::gtest_main frfkit_warnings)
target_compile_definitions(frfkit_tests PRIVATE
  FRFKIT_CLI="$<TARGET_FILE:frfkit>"
  FRFKIT_TEST_PLANT="$<TARGET_FILE:test_plant_program>"
  FRFKIT_DATASETS="${FRFKIT_SOURCE_DATASETS}")
# The tests also see the libraries' internal headers (libfrf/src/io/csv_table.hpp, …).
target_include_directories(frfkit_tests PRIVATE ${PROJECT_SOURCE_DIR}/libfrf/src
  ${PROJECT_SOURCE_DIR}/libmatch/src ${PROJECT_SOURCE_DIR}/apps)
add_dependencies(frfkit_tests frfkit test_plant_program)
gtest_discover_tests(frfkit_tests DISCOVERY_TIMEOUT 60)

# find_package(frfkit) from an installed tree (not with sanitizers: the consumer has none).
if(NOT FRFKIT_SANITIZE)
  add_test(NAME find_package_consumer
    COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_work
      -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
endif()

# The repository stands alone: no tracked file refers outside it (and the check can fail).
add_test(NAME self_contained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/self_contained.sh
  ${PROJECT_SOURCE_DIR})
add_test(NAME self_contained_detects COMMAND bash
  ${CMAKE_CURRENT_SOURCE_DIR}/self_contained_detects.sh)

# The examples of the public headers and the README (```cpp blocks) compile against today's API:
# scripts/extract_examples.py makes one function of each, and the test suite's build builds them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB FRFKIT_PUBLIC_HEADERS CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/libfrf/include/frf/*.hpp" "${PROJECT_SOURCE_DIR}/libmatch/include/match/*.hpp")
add_custom_command(OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/examples.cpp"
  COMMAND Python3::Interpreter "${PROJECT_SOURCE_DIR}/scripts/extract_examples.py"
    "${CMAKE_CURRENT_BINARY_DIR}/examples.cpp" "${PROJECT_SOURCE_DIR}/README.md" ${FRFKIT_PUBLIC_HEADERS}
  DEPENDS "${PROJECT_SOURCE_DIR}/scripts/extract_examples.py" "${PROJECT_SOURCE_DIR}/README.md"
    ${FRFKIT_PUBLIC_HEADERS}
  COMMENT "Collecting the header and README examples")
add_executable(frfkit_examples "${CMAKE_CURRENT_BINARY_DIR}/examples.cpp")
target_link_libraries(frfkit_examples PRIVATE frfkit::frf frfkit::match frfkit_warnings)
# An example shows a value it does not go on to use.
target_compile_options(frfkit_examples PRIVATE -Wno-unused-variable -Wno-unused-but-set-variable)
add_test(NAME examples_compile COMMAND frfkit_examples)

# No function of the libraries or the command line is longer than 80 lines (docs/DESIGN.md), and
# the check can fail.
file(GLOB_RECURSE FRFKIT_CODE CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/libfrf/*.[ch]pp" "${PROJECT_SOURCE_DIR}/libmatch/*.[ch]pp"
  "${PROJECT_SOURCE_DIR}/apps/*.[ch]pp")
add_test(NAME function_lengths COMMAND Python3::Interpreter
  "${PROJECT_SOURCE_DIR}/scripts/function_lengths.py" --max 80 ${FRFKIT_CODE})
add_test(NAME function_lengths_detects COMMAND bash
  "${CMAKE_CURRENT_SOURCE_DIR}/function_lengths_detects.sh"
  "${PROJECT_SOURCE_DIR}/scripts/function_lengths.py")
