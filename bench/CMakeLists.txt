file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sfrcdem::sfrcdem sfrcdem_dev_options)
endforeach()
# W4's set-up is the study-size SHPB config the shpb program runs.
target_compile_definitions(sfrcdem_bench PRIVATE
  SFRCDEM_W4_CONFIG="${PROJECT_SOURCE_DIR}/examples/configs/shpb_study_37x75.json")

# W2 and W3 on a small whole lattice (2,500 balls): the platen forces against the 1-D chain
# answer, equal and opposite, on one and two threads (tests/bench/bench_platens.py).
if(SFRCDEM_BUILD_TESTS)
  set(bench_work ${CMAKE_CURRENT_BINARY_DIR}/test_work)
  file(MAKE_DIRECTORY ${bench_work})
  foreach(workload bonded_compression dense_frictional)
    foreach(threads 1 2)
      add_test(NAME bench/${workload}/platens_match_the_chain_answer_threads_${threads}
        COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/bench_platens.py $<TARGET_FILE:sfrcdem_bench>
                ${workload} ${bench_work}/${workload}_${threads}.json ${threads})
      set_tests_properties(bench/${workload}/platens_match_the_chain_answer_threads_${threads} PROPERTIES LABELS bench)
    endforeach()
  endforeach()
  # W4 runs on a saved study-size specimen, which CI does not have: asked without one it must
  # say what it needs, not crash.
  add_test(NAME bench/sfrc_shpb/asks_for_a_specimen COMMAND sfrcdem_bench --workload sfrc_shpb --json ${bench_work}/w4.json --quiet)
  set_tests_properties(bench/sfrc_shpb/asks_for_a_specimen PROPERTIES LABELS bench
                       PASS_REGULAR_EXPRESSION "sfrc_shpb needs --specimen FILE")
  add_test(NAME bench/neighbor_rebuild/asks_for_a_specimen
           COMMAND sfrcdem_bench --workload neighbor_rebuild --json ${bench_work}/rebuild.json --quiet)
  set_tests_properties(bench/neighbor_rebuild/asks_for_a_specimen PROPERTIES LABELS bench
                       PASS_REGULAR_EXPRESSION "neighbor_rebuild needs --specimen FILE")
endif()
