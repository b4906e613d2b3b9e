cmake_minimum_required(VERSION 3.22)
project(sfrcdem VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only mesoscale DEM of steel-fibre-reinforced concrete")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(sfrcdemDependencies)  # finds Eigen3, xsimd, nlohmann_json; names the Debian package when missing

option(SFRCDEM_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
option(SFRCDEM_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(SFRCDEM_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SFRCDEM_NATIVE "Compile our own tests/examples/bench with -march=native (never the library target)" OFF)
option(SFRCDEM_FUZZ "Build the libFuzzer programs of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

add_library(sfrcdem INTERFACE)
add_library(sfrcdem::sfrcdem ALIAS sfrcdem)
target_compile_features(sfrcdem INTERFACE cxx_std_20)
# Parameter tables ship as JSON data (data/*.json, edited as data, read by io/); each is also
# compiled into a generated header so the header-only library needs no file at run time.
set(SFRCDEM_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated/include)
foreach(table study_groups calibrated_groups shpb_default_config compression_default_config calibrate_default_config
              calibrate_chain_default_config settle_default_config)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/${table}.json SFRCDEM_TABLE_JSON)
  set(SFRCDEM_TABLE_NAME ${table})
  configure_file(cmake/data_table.hpp.in ${SFRCDEM_GENERATED_INCLUDE}/sfrcdem/data/${table}.hpp @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/${table}.json)
endforeach()
target_include_directories(sfrcdem INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SFRCDEM_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sfrcdem INTERFACE Eigen3::Eigen xsimd nlohmann_json::nlohmann_json)

# Settings for our own executables only (tests, examples, bench): never put on the library target.
add_library(sfrcdem_dev_options INTERFACE)
target_compile_options(sfrcdem_dev_options INTERFACE -Wall -Wextra -Wpedantic)
if(SFRCDEM_NATIVE)
  target_compile_options(sfrcdem_dev_options INTERFACE -march=native)
endif()
find_package(OpenMP QUIET)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sfrcdem_dev_options INTERFACE OpenMP::OpenMP_CXX)
endif()

# ---- install / export ------------------------------------------------------
install(DIRECTORY include/sfrcdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${SFRCDEM_GENERATED_INCLUDE}/sfrcdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sfrcdem FILES_MATCHING PATTERN "*.json")
install(TARGETS sfrcdem EXPORT sfrcdemTargets)
set(SFRCDEM_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/sfrcdem)
install(EXPORT sfrcdemTargets NAMESPACE sfrcdem:: DESTINATION ${SFRCDEM_CMAKE_DIR})
configure_package_config_file(cmake/sfrcdemConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sfrcdemConfig.cmake INSTALL_DESTINATION ${SFRCDEM_CMAKE_DIR})
# Header-only: the version does not depend on the architecture.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sfrcdemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sfrcdemConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sfrcdemConfigVersion.cmake
        DESTINATION ${SFRCDEM_CMAKE_DIR})

if(SFRCDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SFRCDEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SFRCDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SFRCDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
