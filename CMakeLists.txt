cmake_minimum_required(VERSION 3.22)
project(fgnmpc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Warnings as errors for the project's own code only (generated protobuf code is compiled without).
set(FG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Werror)
function(fg_strict target)
  target_compile_options(${target} PRIVATE ${FG_WARNINGS})
endfunction()

include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
