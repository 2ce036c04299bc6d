# Multi-process integration tests (label integration): the three executables over Fast DDS,
# mostly in lockstep, compared with the in-process simulator. Each test is a bash script
# (tests/integration/test_*.sh BUILD_DIR DOMAIN_ID) printing "N passed, N failed"; each has
# its own fixed DDS domain id, so that `ctest -j` runs them side by side without crosstalk.
# The real-time tests run alone (RUN_SERIAL): their deadlines need a quiet machine.
find_program(DDMR_BASH bash REQUIRED)

function(ddmr_integration_test name domain timeout)
  add_test(NAME integration_${name}
           COMMAND ${DDMR_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.sh ${PROJECT_BINARY_DIR} ${domain})
  set_tests_properties(integration_${name} PROPERTIES LABELS integration TIMEOUT ${timeout} ${ARGN})
endfunction()

#                      name                                 domain timeout [s]
ddmr_integration_test(lockstep_equals_simulator             41     120)
ddmr_integration_test(latency_under_jitter                  42     120)
ddmr_integration_test(loss_rate                             43     120)
ddmr_integration_test(stability_three_processes             44     180)
ddmr_integration_test(operator_refuses_tau_beyond_tau_max   45     120)
ddmr_integration_test(realtime_smoke                        46     90  RUN_SERIAL TRUE)
ddmr_integration_test(realtime_options                      66     120 RUN_SERIAL TRUE)
ddmr_integration_test(low_rate_realtime                     67     120 RUN_SERIAL TRUE)
ddmr_integration_test(processes_alone                       47     120 RUN_SERIAL TRUE)
ddmr_integration_test(robot_refuses_a_different_design      48     120)
ddmr_integration_test(bad_scenarios                        49     180)
ddmr_integration_test(malicious_samples                    50     180 RUN_SERIAL TRUE)
ddmr_integration_test(soak                                 51     600 RUN_SERIAL TRUE)
ddmr_integration_test(config_mismatch_at_run_time          57     120 RUN_SERIAL TRUE)
ddmr_integration_test(fault_netem_killed                    52     120 RUN_SERIAL TRUE)
ddmr_integration_test(fault_operator_killed                 53     120 RUN_SERIAL TRUE)
ddmr_integration_test(fault_robot_restarted                 54     120 RUN_SERIAL TRUE)
ddmr_integration_test(fault_uplink_outage                   55     90  RUN_SERIAL TRUE)
ddmr_integration_test(fault_late_burst                      56     120 RUN_SERIAL TRUE)
ddmr_integration_test(netem_stalls                          68     90  RUN_SERIAL TRUE)
ddmr_integration_test(four_robots                          58     120 RUN_SERIAL TRUE)
ddmr_integration_test(hosts_netns                          59     120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
ddmr_integration_test(compose                              60     120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
ddmr_integration_test(security_refusals                     62     60)
ddmr_integration_test(security_levels                       63     150 RUN_SERIAL TRUE)
ddmr_integration_test(security_intruder                     64     150 RUN_SERIAL TRUE)
ddmr_integration_test(security_capture                      65     120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# (Domain 61 is the engine test's: tests/engine/.)
