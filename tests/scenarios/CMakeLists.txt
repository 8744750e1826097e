# Closed-loop reproductions of the paper's experiments on the shipped scenarios,
# the safety scenarios, and the golden metrics of every shipped scenario.
seabed_test(scenario_tests
  SOURCES pick_test.cc table_contact_test.cc safety_test.cc power_force_limiting_test.cc
    safety_chain_test.cc events_test.cc settling_test.cc golden_metrics_test.cc golden_comparator.cc
  LIBS seabed_app)
