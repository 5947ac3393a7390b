file(GLOB FRFKIT_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(frfkit ${FRFKIT_APP_SOURCES})
target_link_libraries(frfkit PRIVATE frfkit::frf frfkit::match nlohmann_json::nlohmann_json CLI11::CLI11 frfkit_warnings)
target_compile_definitions(frfkit PRIVATE
  FRFKIT_VERSION="${PROJECT_VERSION}"
  FRFKIT_SOURCE_DATASETS="${FRFKIT_SOURCE_DATASETS}"
  FRFKIT_INSTALL_DATASETS="${FRFKIT_INSTALL_DATASETS}")
install(TARGETS frfkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
