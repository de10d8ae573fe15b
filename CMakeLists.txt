cmake_minimum_required(VERSION 3.16)
project(flexcrank VERSION 0.1.0 LANGUAGES CXX)

# flexcrank: a flexible (Timoshenko FE) connecting rod for slider-crank
# mechanisms, after Fung & Chen (J. Sound Vib. 1997). See README.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLEXCRANK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLEXCRANK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FLEXCRANK_WERROR "Treat warnings in our code as errors" ON)
option(FLEXCRANK_FUZZ "Build the libFuzzer targets (clang only)" OFF)

include(GNUInstallDirs)
# Every executable (the flexcrank tool, tests, benchmarks) lands in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(cmake/FlexcrankTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
find_package(Simbody REQUIRED)
find_package(CLI11 QUIET)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(plugin)
add_subdirectory(apps)
add_subdirectory(examples)

if(FLEXCRANK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXCRANK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FLEXCRANK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Exported package: find_package(flexcrank) then link flexcrank::flexcrank.
include(CMakePackageConfigHelpers)
install(EXPORT flexcrankTargets NAMESPACE flexcrank::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexcrank)
configure_package_config_file(cmake/flexcrankConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/flexcrankConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexcrank)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexcrankConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexcrankConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/flexcrankConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexcrank)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexcrank/models)
