# libFuzzer targets (clang; configured with -DWSMOE_FUZZ=ON, which instruments every target for coverage).
# scripts/fuzz.sh builds them, replays corpus/<target> and fuzzes each for a bounded time.
foreach(name config csv model_json)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE wsmoe_experiment wsmoe_flags)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
