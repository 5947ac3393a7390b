file(GLOB FRFKIT_BENCHMARKS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp")
foreach(src ${FRFKIT_BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE frfkit::frf frfkit::match benchmark::benchmark frfkit_warnings)
endforeach()

# batch_benchmark times the command line itself, and reads the manifest with its reader.
target_sources(batch_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/apps/batch_manifest.cpp)
target_include_directories(batch_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/apps
  ${PROJECT_SOURCE_DIR}/libfrf/src)
target_compile_definitions(batch_benchmark PRIVATE FRFKIT_CLI="$<TARGET_FILE:frfkit>"
  FRFKIT_DATASETS="${FRFKIT_SOURCE_DATASETS}")
add_dependencies(batch_benchmark frfkit)
