cmake_minimum_required(VERSION 3.25)
project(harbour VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "DDS co-simulation of a docking planing boat")

# Options are prefixed HARBOUR_ so a parent project can tell them apart.
option(HARBOUR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HARBOUR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HARBOUR_WERROR "Treat warnings as errors" OFF)
# libFuzzer targets (fuzz/), clang only: scripts/fuzz.sh configures such a tree apart.
option(HARBOUR_BUILD_FUZZ "Build the libFuzzer targets (clang, sanitized tree)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HarbourHelpers)
include(HarbourVersion)
include(HarbourShare)

if(HARBOUR_BUILD_FUZZ)
  # Every library a fuzz target links is instrumented for libFuzzer's coverage and checked by
  # ASan and UBSan (a UBSan finding stops the run, as a crash does).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package (docs/dependencies.md).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(cxxopts REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
# The navigation feed: GeographicLib's local tangent plane (Debian ships its find module outside
# CMake's default path) and gpsd's client library (pkg-config only).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBGPS REQUIRED IMPORTED_TARGET libgps)

# cxxopts' default parser is std::regex, whose templates every file that includes cxxopts.hpp
# instantiates again (about 5 s of compiling each, at -O3); its hand-written parser reads the
# same command lines.
add_compile_definitions(CXXOPTS_NO_REGEX)

# The directory where every executable lands, so the CLI can find its sibling processes.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(HARBOUR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

harbour_add_subdirectories(idl)
harbour_add_subdirectories(libs)
harbour_add_subdirectories(services)
if(HARBOUR_BUILD_TESTS)
  harbour_add_subdirectories(tests)
endif()
if(HARBOUR_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(HARBOUR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  harbour_add_subdirectories(bench)
endif()

include(HarbourPackage)
