# Closed-loop reproductions of the paper's experiments on the shipped scenarios.
seabed_test(scenario_tests
  SOURCES pick_test.cc table_contact_test.cc safety_test.cc
  LIBS seabed_app)
