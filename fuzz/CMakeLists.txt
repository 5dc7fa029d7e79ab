# libFuzzer targets (HJZONES_FUZZ=ON, clang only; docs/fuzzing.md). The top-level CMakeLists.txt
# compiles everything with -fsanitize=fuzzer-no-link,address,undefined; the targets link the
# libFuzzer driver too. scripts/fuzz.sh builds and runs them.
foreach(target fuzz_scenario fuzz_value_file fuzz_arguments)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE hjzones_io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# Writes the value-file seeds (fuzz/corpus/fuzz_value_file) with write_value_file; an ordinary
# program (libFuzzer's main is not linked in).
add_executable(value_file_seeds value_file_seeds.cpp)
target_link_libraries(value_file_seeds PRIVATE hjzones_io)
