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

# The umbrella header reaches every public header (the compiler's own dependency list).
get_target_property(sfrcdem_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME umbrella_header/reaches_every_public_header
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/umbrella_header.py ${CMAKE_CXX_COMPILER}
          ${PROJECT_SOURCE_DIR}/include ${SFRCDEM_GENERATED_INCLUDE} ${sfrcdem_eigen_include})
set_tests_properties(umbrella_header/reaches_every_public_header PROPERTIES LABELS unit)

# The VTK series (io/vtk_series.hpp, docs/measurements.md §4) read back by VTK itself: one case of
# the unit test writes a small series and its expected.json into the fixture folder, then
# Debian's /usr/bin/python3 with python3-vtk9 reads every file the .pvd lists.
set(vtk_series_work ${CMAKE_CURRENT_BINARY_DIR}/vtk_series_work)
add_test(NAME vtk_series/write_for_python
  COMMAND unit_test_vtk_series "--test-case=*the series the Python check reads")
set_tests_properties(vtk_series/write_for_python PROPERTIES LABELS unit FIXTURES_SETUP vtk_series
                     ENVIRONMENT SFRCDEM_VTK_SERIES_DIR=${vtk_series_work})
add_test(NAME vtk_series/python_vtk_reads_every_file
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/vtk_read_back.py ${vtk_series_work})
set_tests_properties(vtk_series/python_vtk_reads_every_file PROPERTIES LABELS unit FIXTURES_REQUIRED vtk_series)

# A downstream project that uses the installed package with find_package(sfrcdem CONFIG).
add_test(NAME cmake_consumer
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_consumer_work
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_consumer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_consumer/run.cmake)
set_tests_properties(cmake_consumer PROPERTIES LABELS unit)

# The example programs end to end on small configs (label 'examples'): outputs written, results
# in bounds, a saved specimen reloads to the same test result, bad input exits 1 naming the key.
if(SFRCDEM_BUILD_EXAMPLES)
  set(run_example ${CMAKE_CURRENT_SOURCE_DIR}/examples/run_example.cmake)
  set(example_work ${CMAKE_CURRENT_BINARY_DIR}/examples_work)
  set(shpb_small ${CMAKE_CURRENT_SOURCE_DIR}/examples/shpb_small.json)
  add_test(NAME examples/shpb/small_sfrc_disc_end_to_end
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${shpb_small};--out;${example_work}/shpb_built;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/shpb_built/results.json
            "-DFILES=${example_work}/shpb_built/gauges.csv;${example_work}/shpb_built/history.csv;${example_work}/shpb_built/specimen.csv;${example_work}/shpb_built/specimen_history.csv;${example_work}/shpb_built/specimen.json;${example_work}/shpb_built/specimen.bin;${example_work}/shpb_built/specimen.vtu;${example_work}/shpb_built/vtk/shpb.pvd"
            "-DCHECKS=specimen.aggregates|gt|0;specimen.fibers|gt|0;specimen.source|is|built;peak_stress_pa|gt|1e6;strain_at_peak|gt|0;strain_rate_per_s|gt|50;strain_rate_per_s|lt|400;max_equilibrium_r_before_peak|lt|0.1;dif|gt|1;dif_reported|is|ON;static_strength_source|is|computed;static_strength_pa|gt|20e6;static_strength_pa|lt|60e6;dif_ceb_fip_1990|gt|1;dif_fib_mc2010|gt|1;dif_tedesco_ross_1998|gt|1;specimen.cracks|gt|0;specimen.residual_contact_ratio|lt|1"
            -P ${run_example})
  set_tests_properties(examples/shpb/small_sfrc_disc_end_to_end PROPERTIES LABELS examples FIXTURES_SETUP shpb_built)
  # The same test on the specimen the first run saved.
  file(READ ${shpb_small} shpb_reload)
  string(JSON shpb_reload SET "${shpb_reload}" specimen_file "\"${example_work}/shpb_built/specimen.json\"")
  file(WRITE ${example_work}/shpb_reload_full.json "${shpb_reload}")
  add_test(NAME examples/shpb/reloaded_specimen_gives_the_same_result
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb>
            "-DARGS=${example_work}/shpb_reload_full.json;--out;${example_work}/shpb_loaded;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/shpb_loaded/results.json
            "-DCHECKS=specimen.source|is|loaded"
            -DSAME_AS=${example_work}/shpb_built/results.json
            "-DSAME_KEYS=peak_stress_pa;strain_at_peak;strain_rate_per_s;max_equilibrium_r_before_peak;specimen.cracks;specimen.particles;static_strength_pa"
            -P ${run_example})
  set_tests_properties(examples/shpb/reloaded_specimen_gives_the_same_result PROPERTIES LABELS examples
                       FIXTURES_REQUIRED shpb_built)
  # Two threads: the same test result as the one-thread run, the static strength included.
  add_test(NAME examples/shpb/two_threads_give_the_same_result
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb>
            "-DARGS=${example_work}/shpb_reload_full.json;--out;${example_work}/shpb_threads;--quiet;--threads;2"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/shpb_threads/results.json
            "-DCHECKS=numerics.threads_used|eq|2"
            -DSAME_AS=${example_work}/shpb_built/results.json
            "-DSAME_KEYS=peak_stress_pa;strain_at_peak;strain_rate_per_s;max_equilibrium_r_before_peak;specimen.cracks;static_strength_pa;dif;numerics.dem_steps"
            -P ${run_example})
  set_tests_properties(examples/shpb/two_threads_give_the_same_result PROPERTIES LABELS examples
                       FIXTURES_REQUIRED shpb_built)
  file(WRITE ${example_work}/shpb_bad_bar.json "{\"incident_bar\": {\"length_m\": -1.0}}")
  add_test(NAME examples/shpb/negative_bar_length_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${example_work}/shpb_bad_bar.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.incident_bar.length_m" -P ${run_example})
  file(WRITE ${example_work}/shpb_bad_groups.json "{\"groups\": \"studdy\"}")
  add_test(NAME examples/shpb/unknown_group_table_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${example_work}/shpb_bad_groups.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.groups" -P ${run_example})
  add_test(NAME examples/shpb/resume_without_checkpoint_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=--resume;--out;${example_work}/shpb_none;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=no checkpoint" -P ${run_example})
  # settle's seed is read as an integer with its path named (not a JSON library type error).
  file(WRITE ${example_work}/settle_bad_seed.json "{\"seed\": \"one\"}")
  add_test(NAME examples/settle/bad_seed_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:settle> "-DARGS=${example_work}/settle_bad_seed.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.seed" -P ${run_example})
  set_tests_properties(examples/settle/bad_seed_is_named PROPERTIES LABELS examples)
  file(WRITE ${example_work}/specimen_bad_key.json "{\"matrix\": {\"porsity\": 0.45}}")
  add_test(NAME examples/build_specimen/unknown_key_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:build_specimen> "-DARGS=${example_work}/specimen_bad_key.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=matrix.porsity" -P ${run_example})
  # The fibre tests with the study's fibre bond: V1 (E_fibre = 203 GPa within 3 %), the bond's
  # 3500 MPa as the strength, and the study interface's pull-out ending in a fibre rupture.
  add_test(NAME examples/fiber_tests/study_fibre_end_to_end
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fiber_tests> "-DARGS=--out;${example_work}/fiber_tests;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/fiber_tests/results.json
            "-DFILES=${example_work}/fiber_tests/fiber_tension.csv;${example_work}/fiber_tests/pullout.csv"
            "-DCHECKS=youngs_modulus_fiber_pa|gt|196.9e9;youngs_modulus_fiber_pa|lt|209.1e9;tensile_strength_fiber_pa|gt|3.49e9;tensile_strength_fiber_pa|lt|3.51e9;peak_pullout_load_n|gt|0;pullout.peak_load_n|le|2749;pullout.fiber_ruptured|is|ON"
            -P ${run_example})
  # The calibrated SFRC1 default of compression is a concrete (docs/calibration.md §4): UCS 30–60 MPa,
  # peak strain 0.15–0.3 %, E 20–40 GPa, bonded stress free (locked-in stress under 1 % of 30 MPa,
  # at most 0.5 % of the bonds broken before 10 % of the peak).
  add_test(NAME examples/compression/calibrated_sfrc1_is_concrete_like
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:compression> "-DARGS=--out;${example_work}/compression;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/compression/results.json
            "-DFILES=${example_work}/compression/stress_strain.csv;${example_work}/compression/specimen_history.csv"
            "-DCHECKS=ucs_pa|gt|30e6;ucs_pa|lt|60e6;strain_at_peak|gt|0.0015;strain_at_peak|lt|0.003;youngs_modulus_pa|gt|20e9;youngs_modulus_pa|lt|40e9;locked_in_stress_pa|lt|3e5;locked_in_stress_pa|gt|-3e5;bonds_broken_before_10_percent_of_peak_fraction|le|0.005"
            -P ${run_example})
  set_tests_properties(examples/compression/calibrated_sfrc1_is_concrete_like PROPERTIES LABELS examples
                       FIXTURES_SETUP compression_built)
  # The plot command (docs/measurements.md §3) on both outputs: every PNG written, not empty.
  add_test(NAME examples/plot_run/figures_of_both_tests
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/plot_run.sh ${PROJECT_SOURCE_DIR}/scripts/plot_run.py
            ${example_work}/figures ${example_work}/compression ${example_work}/shpb_built)
  set_tests_properties(examples/plot_run/figures_of_both_tests PROPERTIES LABELS examples
                       FIXTURES_REQUIRED "compression_built;shpb_built")
  # The campaign driver (docs/campaign.md): SIGTERM and resume, the table, the figures, the
  # job-array files and a bad config, on two mixes at two rates (a few minutes).
  add_test(NAME examples/campaign/stop_resume_table_and_figures
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/campaign.sh ${PROJECT_SOURCE_DIR}/scripts/campaign.py
            ${CMAKE_CURRENT_SOURCE_DIR}/examples/campaign_tiny.json $<TARGET_FILE_DIR:shpb> ${example_work}/campaign)
  add_test(NAME examples/campaign/config_reader_mutations
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/campaign_config_mutations.py
            ${PROJECT_SOURCE_DIR}/scripts/campaign.py ${CMAKE_CURRENT_SOURCE_DIR}/examples/campaign_tiny.json
            ${example_work}/campaign_mutations)
  set_tests_properties(examples/campaign/stop_resume_table_and_figures examples/campaign/config_reader_mutations
                       PROPERTIES LABELS examples)
  # Without a static strength source the SHPB reports no DIF; a stated value needs its origin.
  file(WRITE ${example_work}/shpb_no_strength_source.json "{\"static_strength\": {\"value_pa\": 40e6}}")
  add_test(NAME examples/shpb/static_strength_without_source_is_refused
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${example_work}/shpb_no_strength_source.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.static_strength.source" -P ${run_example})
  file(WRITE ${example_work}/shpb_value_without_note.json "{\"static_strength\": {\"source\": \"value\", \"value_pa\": 40e6}}")
  add_test(NAME examples/shpb/stated_static_strength_without_note_is_refused
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${example_work}/shpb_value_without_note.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.static_strength.note" -P ${run_example})
  file(READ ${shpb_small} shpb_none)
  string(JSON shpb_none SET "${shpb_none}" static_strength "{\"source\": \"none\"}")
  file(WRITE ${example_work}/shpb_none.json "${shpb_none}")
  add_test(NAME examples/shpb/no_static_strength_no_dif
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb> "-DARGS=${example_work}/shpb_none.json;--out;${example_work}/shpb_none;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/shpb_none/results.json
            "-DCHECKS=dif_reported|is|OFF;static_strength_source|is|none;peak_stress_pa|gt|1e6" -P ${run_example})
  set_tests_properties(examples/shpb/static_strength_without_source_is_refused
                       examples/shpb/stated_static_strength_without_note_is_refused
                       examples/shpb/no_static_strength_no_dif PROPERTIES LABELS examples)
  # SIGTERM mid-run: checkpoint, exit 143, --resume to the uninterrupted result (docs/reliability.md §2).
  add_test(NAME examples/compression/sigterm_then_resume_is_the_uninterrupted_run
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/signal_resume.sh $<TARGET_FILE:compression>
            ${CMAKE_CURRENT_SOURCE_DIR}/examples/compression_tiny.json ${example_work}/compression_signal
            ucs_pa strain_at_peak youngs_modulus_pa poisson_ratio steps cracks_at_end
            specimen_end.fragments specimen_end.residual_contact_ratio_core)
  set_tests_properties(examples/compression/sigterm_then_resume_is_the_uninterrupted_run PROPERTIES LABELS examples)
  # shpb_records on the noisy record that ships in examples/records (docs/shpb_records.md §7):
  # within 0.5 % (peak) and 1 % (plateau rate) of the same record without noise, offsets or
  # spike through the same config (50.064 MPa, 49.089 1/s), the front within 2 samples of
  # the clean record's 250.4 us; then a bad bridge constant and a missing config, named.
  set(records_config ${PROJECT_SOURCE_DIR}/examples/configs/shpb_records.json)
  add_test(NAME examples/shpb_records/noisy_record_end_to_end
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb_records>
            "-DARGS=${records_config};--out;${example_work}/shpb_records;--quiet"
            -DWORK_DIR=${example_work} -DRESULTS=${example_work}/shpb_records/results.json
            "-DFILES=${example_work}/shpb_records/gauges.csv;${example_work}/shpb_records/history.csv"
            "-DCHECKS=peak_stress_pa|gt|49.81e6;peak_stress_pa|lt|50.31e6;strain_rate_per_s|gt|48.60;strain_rate_per_s|lt|49.58;picking.method|is|robust;picking.incident_arrival_time_s|gt|248.7e-6;picking.incident_arrival_time_s|lt|252.1e-6;dispersion.corrected|is|OFF;dif_reported|is|OFF"
            -P ${run_example})
  file(READ ${records_config} records_bad)
  string(JSON records_bad SET "${records_bad}" record file "\"${PROJECT_SOURCE_DIR}/examples/records/shpb_titanium_noisy.csv\"")
  string(JSON records_bad SET "${records_bad}" incident_bar gauges 1 bridge gauge_factor "-2.1")
  file(WRITE ${example_work}/shpb_records_bad_gauge_factor.json "${records_bad}")
  add_test(NAME examples/shpb_records/bad_gauge_factor_is_named
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb_records> "-DARGS=${example_work}/shpb_records_bad_gauge_factor.json;--quiet"
            -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=config.incident_bar.gauges.1..bridge.gauge_factor must be > 0"
            -P ${run_example})
  add_test(NAME examples/shpb_records/missing_config_is_refused
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:shpb_records> "-DARGS=--quiet" -DWORK_DIR=${example_work} -DEXPECT_RC=1
            "-DEXPECT_STDERR=a config file is needed" -P ${run_example})
  set_tests_properties(examples/shpb_records/noisy_record_end_to_end examples/shpb_records/bad_gauge_factor_is_named
                       examples/shpb_records/missing_config_is_refused PROPERTIES LABELS examples)
  foreach(example compression calibrate fiber_tests calibrate_chain shpb_records)
    file(WRITE ${example_work}/${example}_bad_key.json "{\"no_such_key\": 1}")
    add_test(NAME examples/${example}/unknown_key_is_named
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${example}> "-DARGS=${example_work}/${example}_bad_key.json;--quiet"
              -DWORK_DIR=${example_work} -DEXPECT_RC=1 "-DEXPECT_STDERR=no_such_key" -P ${run_example})
    set_tests_properties(examples/${example}/unknown_key_is_named PROPERTIES LABELS examples)
  endforeach()
  set_tests_properties(examples/fiber_tests/study_fibre_end_to_end PROPERTIES LABELS examples)
  set_tests_properties(examples/shpb/negative_bar_length_is_named examples/shpb/unknown_group_table_is_named
                       examples/shpb/resume_without_checkpoint_is_named
                       examples/build_specimen/unknown_key_is_named PROPERTIES LABELS examples)
endif()
