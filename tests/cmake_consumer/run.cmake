# Installs sfrcdem into a scratch prefix, then configures, builds and runs a consumer project
# that finds it with find_package(sfrcdem CONFIG REQUIRED).
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
foreach(step
    "-S;${SOURCE_DIR};-B;${WORK_DIR}/lib;-DSFRCDEM_BUILD_TESTS=OFF;-DSFRCDEM_BUILD_EXAMPLES=OFF;-DSFRCDEM_BUILD_BENCH=OFF;-DCMAKE_INSTALL_PREFIX=${prefix}"
    "--install;${WORK_DIR}/lib"
    "-S;${CONSUMER_DIR};-B;${WORK_DIR}/app;-DCMAKE_PREFIX_PATH=${prefix};-DCMAKE_BUILD_TYPE=Release"
    "--build;${WORK_DIR}/app")
  execute_process(COMMAND ${CMAKE_COMMAND} ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake ${step} failed:\n${out}\n${err}")
  endif()
endforeach()
execute_process(COMMAND ${WORK_DIR}/app/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer failed: ${out}")
endif()
message(STATUS "consumer: ${out}")
