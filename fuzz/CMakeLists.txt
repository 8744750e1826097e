# libFuzzer targets (issue 19, "Fuzzing that stays"; docs/fuzzing.md). Only
# with -DSEABED_FUZZ=ON and clang: the top CMakeLists.txt then instruments all
# of our code (-fsanitize=fuzzer-no-link,address,undefined); these executables
# add libFuzzer's main. scripts/fuzz.sh builds them, makes the seed corpora
# from the repository's files and runs each one.
set(seabed_fuzz_targets
  fuzz_scenario_loader   # app/scenario_loader.h parse_scenario
  fuzz_sweep_loader      # app/sweep.h load_sweep_text
  fuzz_set_override      # one `--set path=value` on a valid scenario
  fuzz_ws_message        # a WebSocket text message: parse_json_input, param_kind, lookup_param, the set path
  fuzz_requests          # web/requests.h: a WebSocket message, an HTTP body and header, classified
  fuzz_http_path)        # StaticFiles::resolve, mime_type, check_content_length, the echo clipping
add_custom_target(fuzz_all)
foreach(target IN LISTS seabed_fuzz_targets)
  string(REGEX REPLACE "^fuzz_" "" stem "${target}")
  add_executable(${target} ${stem}.cc)
  target_link_libraries(${target} PRIVATE seabed_server seabed_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
  add_dependencies(fuzz_all ${target})
endforeach()
