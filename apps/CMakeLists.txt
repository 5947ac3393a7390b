file(GLOB FRFKIT_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")

# How the subcommand files compile, for both targets below.
add_library(frfkit_app_settings INTERFACE)
target_link_libraries(frfkit_app_settings INTERFACE frfkit::frf frfkit::match
  nlohmann_json::nlohmann_json CLI11::CLI11 frfkit_warnings)
target_include_directories(frfkit_app_settings INTERFACE ${PROJECT_SOURCE_DIR}/libfrf/src)
target_compile_definitions(frfkit_app_settings INTERFACE
  FRFKIT_VERSION="${PROJECT_VERSION}"
  FRFKIT_SOURCE_DATASETS="${FRFKIT_SOURCE_DATASETS}"
  FRFKIT_INSTALL_DATASETS="${FRFKIT_INSTALL_DATASETS}")

# The subcommands and the pipeline they share (estimate_frf, match_model, batch items), as a
# library that the executable and the Python module (python/) link: compiled as one translation
# unit per batch of files, since CLI11 is header only (Debian's 2.1 has no precompiled mode) and
# every file that includes it otherwise compiles all of CLI::App at -O3 again. Two batches, for
# two cores; position independent, for the module.
set(FRFKIT_CLI_SOURCES ${FRFKIT_APP_SOURCES})
list(FILTER FRFKIT_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(frfkit_cli STATIC ${FRFKIT_CLI_SOURCES})
target_link_libraries(frfkit_cli PUBLIC frfkit_app_settings)
target_include_directories(frfkit_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(frfkit_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6
  POSITION_INDEPENDENT_CODE ON)

add_executable(frfkit main.cpp)
target_link_libraries(frfkit PRIVATE frfkit_cli)
install(TARGETS frfkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The same files one by one, never built by default: their entries in compile_commands.json, for
# clang-tidy and editors (the batches above stand in their place there).
add_library(frfkit_app_files OBJECT EXCLUDE_FROM_ALL ${FRFKIT_APP_SOURCES})
target_link_libraries(frfkit_app_files PRIVATE frfkit_app_settings)
