# src/ by subsystem (docs/DESIGN.md): common (errors, metadata, atomic files), io (logs, FRF and
# plant files), plant, experiment (excitation, runner, sensors), estimate, features. Its headers
# are internal; libmatch, the apps and the tests reach src/common through the PRIVATE path.
file(GLOB_RECURSE FRF_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(frf ${FRF_SOURCES})
add_library(frfkit::frf ALIAS frf)
set_target_properties(frf PROPERTIES OUTPUT_NAME frfkit_frf EXPORT_NAME frf POSITION_INDEPENDENT_CODE ON)
target_compile_features(frf PUBLIC cxx_std_20)
target_include_directories(frf PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(frf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(frf
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::FFTW3 Threads::Threads
          $<BUILD_INTERFACE:frfkit_warnings>)

install(TARGETS frf EXPORT frfkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/frf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
