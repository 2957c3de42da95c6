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
# The libraries link no imgcodecs (PNG files go through libpng, world/ImageFile.h): Debian's build
# of it loads GDAL and ~90 more shared libraries at start-up. The tests read images with it.
set(WINNAV_OPENCV_LIBS opencv_core opencv_imgproc opencv_features2d)
find_package(PNG REQUIRED)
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
# Each module is installed and exported as winnav::<name> (see "Installing" below).
include(GNUInstallDirs)
function(winnav_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(winnav_${name} STATIC ${ARG_SOURCES})
  target_include_directories(winnav_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(winnav_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(winnav_${name} PROPERTIES EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY WINNAV_MODULES winnav_${name})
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

# Installing: `cmake --install build/release --prefix P` puts the two programs in P/bin, the
# headers in P/include/winnav, every module in P/lib and a package in P/lib/cmake/winnav, so
# that a robot runtime writes find_package(winnav) and links winnav::eval (simulator and
# metrics, no LibTorch) or winnav::train (the agents and their models). tests/package builds a
# program against an installed prefix.
include(CMakePackageConfigHelpers)
get_property(winnav_modules GLOBAL PROPERTY WINNAV_MODULES)
install(TARGETS ${winnav_modules} EXPORT winnavTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS winnav winnav-world winnav-torch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/winnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT winnavTargets NAMESPACE winnav:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/winnav)
configure_package_config_file(cmake/winnavConfig.cmake.in ${CMAKE_BINARY_DIR}/winnavConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/winnav)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/winnavConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/winnavConfig.cmake ${CMAKE_BINARY_DIR}/winnavConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/winnav)
if(WINNAV_BUILD_TESTS)
  add_test(NAME Package.ConsumerBuildsAgainstTheInstalledPrefix
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/package/test_package.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(Package.ConsumerBuildsAgainstTheInstalledPrefix PROPERTIES LABELS "integration" TIMEOUT 900)
endif()
