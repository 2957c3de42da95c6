cmake_minimum_required(VERSION 3.22)
project(winnav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WINNAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(WINNAV_WARNINGS_AS_ERRORS "Treat warnings in winnav targets as errors" OFF)

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ICU REQUIRED COMPONENTS uc)

# Default location of the shared real data (tests skip when it is absent).
set(WINNAV_DEFAULT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding mp3d/ and bert-base-uncased/")

# Warnings apply to our own targets only.
function(winnav_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(WINNAV_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# winnav_add_module(<name> SOURCES ... DEPS ...): one folder = one namespace = one target.
function(winnav_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(winnav_${name} STATIC ${ARG_SOURCES})
  target_include_directories(winnav_${name} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_link_libraries(winnav_${name} PUBLIC ${ARG_DEPS})
  winnav_set_warnings(winnav_${name})
endfunction()

add_subdirectory(src)

# The `sanitize` preset (clang, ASan + UBSan) builds the libFuzzer harnesses (tests/fuzz) and the
# test binaries that need no LibTorch, instead of the program and its LibTorch tests.
option(WINNAV_SANITIZE "build the fuzzers and the LibTorch-free tests instead of the program" OFF)
if(WINNAV_SANITIZE)
  add_subdirectory(tests/fuzz)
  if(WINNAV_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  return()
endif()

if(WINNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# LibTorch targets (models/, train/) and their tests.
if(EXISTS ${CMAKE_SOURCE_DIR}/cmake/torch_modules.cmake)
  include(cmake/torch_modules.cmake)
endif()
add_subdirectory(apps/winnav)
