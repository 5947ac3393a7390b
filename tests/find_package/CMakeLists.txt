# A separate project that uses an installed frfkit through find_package (the packaging of docs/DESIGN.md).
cmake_minimum_required(VERSION 3.22)
project(frfkit_consumer LANGUAGES CXX)
find_package(frfkit 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE frfkit::frf)
