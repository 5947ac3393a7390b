cmake_minimum_required(VERSION 3.22)
project(frfkit VERSION 0.1.0 DESCRIPTION "Identification of flexible robot drive trains" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FRFKIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FRFKIT_BUILD_BENCHMARKS "Build the Google Benchmark programs (when benchmark is found)" ON)
option(FRFKIT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(FRFKIT_CCACHE "Compile through ccache when it is found" ON)

# ccache with paths under the source tree hashed relative to it (CCACHE_BASEDIR), so that another
# clone of the repository reuses the cache. Set before any target: it initialises their
# CXX_COMPILER_LAUNCHER. A launcher given on the command line wins.
if(FRFKIT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(FRFKIT_CCACHE_PROGRAM ccache)
  if(FRFKIT_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER
      "${CMAKE_COMMAND}" -E env "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}" "${FRFKIT_CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt 2.7 REQUIRED)

# Warnings as errors for the project's own code only (never exported).
add_library(frfkit_warnings INTERFACE)
# -Wrestrict is off: GCC 12 reports false positives inside libstdc++'s std::string at -O3
# (GCC bug 105329), on code as plain as `"a" + std::string(b)`.
target_compile_options(frfkit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Werror
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(FRFKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the bundled data sets live in the build tree and once installed.
set(FRFKIT_SOURCE_DATASETS "${CMAKE_CURRENT_SOURCE_DIR}/datasets")
set(FRFKIT_INSTALL_DATASETS "${CMAKE_INSTALL_FULL_DATADIR}/frfkit/datasets")

add_subdirectory(libfrf)
add_subdirectory(libmatch)
add_subdirectory(apps)

if(FRFKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(python)
if(FRFKIT_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  endif()
endif()

# Packaging: find_package(frfkit) gives frfkit::frf and frfkit::match.
include(CMakePackageConfigHelpers)
install(EXPORT frfkitTargets NAMESPACE frfkit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frfkit)
configure_package_config_file(cmake/frfkitConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/frfkitConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frfkit)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/frfkitConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/frfkitConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/frfkitConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frfkit)
install(DIRECTORY datasets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/frfkit/datasets)
