# src/ by subsystem (docs/DESIGN.md): match (parameters, closed forms, fits, model files) and
# feedforward (trajectory, inverse-dynamics feed-forward, servo, closed-loop validation).
file(GLOB_RECURSE MATCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(match ${MATCH_SOURCES})
add_library(frfkit::match ALIAS match)
set_target_properties(match PROPERTIES OUTPUT_NAME frfkit_match EXPORT_NAME match
  POSITION_INDEPENDENT_CODE ON)
target_compile_features(match PUBLIC cxx_std_20)
target_include_directories(match PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(match PRIVATE ${PROJECT_SOURCE_DIR}/libfrf/src)
# Ceres and NLopt stay out of the public headers (docs/DESIGN.md).
target_link_libraries(match
  PUBLIC frfkit::frf
  PRIVATE Ceres::ceres NLopt::nlopt nlohmann_json::nlohmann_json
    $<BUILD_INTERFACE:frfkit_warnings>)

install(TARGETS match EXPORT frfkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/match DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
