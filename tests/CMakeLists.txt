# One doctest main, built once; every tests/<folder>/test_*.cpp becomes its own executable so a
# file compiles (and fails) on its own, and each test case is registered with CTest.
find_package(doctest CONFIG QUIET)
if(NOT doctest_FOUND)
  message(FATAL_ERROR "The tests need doctest: install the Debian package 'doctest-dev' "
                      "(apt-get install doctest-dev), or run scripts/install-deps.sh")
endif()
include(doctest)

add_library(sfrcdem_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(sfrcdem_doctest_main PUBLIC doctest::doctest sfrcdem::sfrcdem sfrcdem_dev_options)

foreach(folder unit physics property validation)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    set(target ${folder}_${name})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE sfrcdem_doctest_main)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    # Long runs carry the 'validation' label and stay out of the default run (ctest -LE validation).
    doctest_discover_tests(${target} TEST_PREFIX "${folder}/${name}/" PROPERTIES LABELS ${folder}
                           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endforeach()

# A downstream project that uses the installed package with find_package(sfrcdem CONFIG).
add_test(NAME cmake_consumer
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_consumer_work
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_consumer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_consumer/run.cmake)
set_tests_properties(cmake_consumer PROPERTIES LABELS unit)
