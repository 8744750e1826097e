# Contact-mode supervisor, limits and safety metrics. Sees the controller's
# output and the reference; no engine, no web.
add_library(seabed_safety contact_supervisor.cc)
target_include_directories(seabed_safety PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_safety PUBLIC seabed_control PRIVATE seabed_warnings)
