# libFuzzer harnesses for the readers (configure with CC=clang CXX=clang++
# -DAINB_FUZZ=ON -DAINB_WITH_TORCH=OFF -DAINB_WITH_GL=OFF); see scripts/fuzz.sh.
# The session and safetensors readers are torch- and GL-free sources of app/
# and ml/, compiled into their harnesses directly.
set(fuzz_extra_session ${PROJECT_SOURCE_DIR}/app/studio/session.cpp)
set(fuzz_extra_safetensors ${PROJECT_SOURCE_DIR}/ml/safetensors.cpp)
foreach(h bvh npz gltf joint_map session safetensors training_data)
  add_executable(fuzz_${h} fuzz_${h}.cpp ${fuzz_extra_${h}})
  target_link_libraries(fuzz_${h} PRIVATE ainb_motion)
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
