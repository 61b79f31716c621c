# libFuzzer harnesses for the readers (configure with CC=clang CXX=clang++
# -DAINB_FUZZ=ON -DAINB_WITH_TORCH=OFF -DAINB_WITH_GL=OFF); see scripts/fuzz.sh.
foreach(h bvh npz gltf joint_map)
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE ainb_motion)
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
