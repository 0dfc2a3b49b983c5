find_package(GTest REQUIRED)
include(GoogleTest)

add_library(gg_test_support INTERFACE)
target_include_directories(gg_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(gg_test_support INTERFACE GTest::gtest_main)

# Fast unit and conformance tests: label "unit".
add_executable(unit_tests
  unit/test_scene.cpp unit/test_initial_conditions.cpp unit/test_theory.cpp unit/test_fits.cpp
  unit/test_h5md.cpp unit/test_huge_pages.cpp unit/test_pair_scan.cpp unit/test_event_queue.cpp unit/test_rules.cpp unit/test_contact_time.cpp
  unit/test_observers.cpp unit/test_edmd.cpp unit/test_softdem.cpp unit/test_restart.cpp unit/test_fuzz_scene.cpp unit/test_fuzz_checkpoint.cpp
  unit/test_thermostat.cpp unit/test_mixture.cpp unit/test_rough_mixture.cpp unit/test_shear.cpp)
target_link_libraries(unit_tests PRIVATE gg_edmd gg_softdem gg_test_support ${HDF5_C_LIBRARIES})
target_include_directories(unit_tests PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(unit_tests PRIVATE GG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Validation against theory: label "validation" (and "long" for the slow ones).
add_executable(validation_tests validation/test_edmd_validation.cpp validation/test_mixture_validation.cpp)
target_link_libraries(validation_tests PRIVATE gg_edmd gg_test_support)
gtest_discover_tests(validation_tests PROPERTIES LABELS "validation" DISCOVERY_TIMEOUT 60)
add_executable(softdem_validation_tests validation/test_softdem_validation.cpp)
target_link_libraries(softdem_validation_tests PRIVATE gg_softdem gg_edmd gg_test_support)
# Label "long" only (a list of labels does not pass through gtest_discover_tests).
gtest_discover_tests(softdem_validation_tests PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)
add_executable(tails_validation_tests validation/test_tails_validation.cpp)
target_link_libraries(tails_validation_tests PRIVATE gg_edmd gg_test_support)
gtest_discover_tests(tails_validation_tests PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)

# Command-line contract tests (exit codes, messages, files): label "cli".
foreach(engine edmd softdem)
  add_test(NAME cli_contract_${engine}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_cli.py
                   $<TARGET_FILE:${engine}> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_contract_${engine} PROPERTIES LABELS cli TIMEOUT 900)
  add_test(NAME restart_${engine}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_restart_cli.py
                   $<TARGET_FILE:${engine}> ${CMAKE_SOURCE_DIR})
  set_tests_properties(restart_${engine} PROPERTIES LABELS cli TIMEOUT 900)
  add_test(NAME mdanalysis_${engine}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_mdanalysis.py
                   $<TARGET_FILE:${engine}> ${CMAKE_SOURCE_DIR})
  set_tests_properties(mdanalysis_${engine} PROPERTIES LABELS cli TIMEOUT 300)
  add_test(NAME robustness_${engine}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_robustness.py
                   $<TARGET_FILE:${engine}> ${CMAKE_SOURCE_DIR})
  set_tests_properties(robustness_${engine} PROPERTIES LABELS cli TIMEOUT 900)
endforeach()
add_test(NAME docs_commands
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_docs.py $<TARGET_FILE:edmd>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(docs_commands PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME sweep_runner
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_sweep.py ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR})
set_tests_properties(sweep_runner PROPERTIES LABELS cli TIMEOUT 600)
add_test(NAME install_tree
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_install.py ${CMAKE_BINARY_DIR})
set_tests_properties(install_tree PROPERTIES LABELS cli TIMEOUT 600)
if(TARGET gg_python)
  add_test(NAME python_module
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_python.py ${CMAKE_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES LABELS cli TIMEOUT 600)
endif()
add_test(NAME engines_same_layout
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_engines.py
                 $<TARGET_FILE:edmd> $<TARGET_FILE:softdem> ${CMAKE_SOURCE_DIR})
set_tests_properties(engines_same_layout PROPERTIES LABELS cli TIMEOUT 900)

# Benchmarks (not tests): docs/benchmarks.md.
if(GG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_edmd bench/bench_edmd.cpp)
  target_link_libraries(bench_edmd PRIVATE gg_edmd benchmark::benchmark)
  target_include_directories(bench_edmd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  add_executable(bench_softdem bench/bench_softdem.cpp)
  target_link_libraries(bench_softdem PRIVATE gg_softdem benchmark::benchmark)
  target_include_directories(bench_softdem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
endif()
add_test(NAME clustering_study
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_clustering_study.py ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR})
set_tests_properties(clustering_study PROPERTIES LABELS long TIMEOUT 600)
