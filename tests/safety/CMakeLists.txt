seabed_test(safety_tests
  SOURCES contact_supervisor_test.cc body_regions_test.cc collision_metrics_test.cc
  LIBS seabed_safety)
