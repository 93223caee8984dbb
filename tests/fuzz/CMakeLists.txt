# libFuzzer targets for every text parser (clang only: configure with CC=clang CXX=clang++ and
# -DRIPSNAV_BUILD_FUZZ=ON). Each accepts any input: a parse either succeeds or throws InputError.
foreach(name movingai scenario mesh points_csv world_json ros_yaml octomap)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ripsnav::maps)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND fuzzers fuzz_${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${fuzzers})
