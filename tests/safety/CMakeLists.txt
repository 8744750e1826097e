seabed_test(safety_tests
  SOURCES contact_supervisor_test.cc
  LIBS seabed_safety)
