# The training-only ainb (scripts/build.sh --training-only into build-train/):
# it has train and info and nothing that needs the renderer, glTF or cairo;
# it reads BVH and refuses the other formats in one line; --device cuda on
# Debian's CPU-only LibTorch is one line naming the reason; and it trains
# from a file `train --export-windows` wrote (with the shared data).
# Reproduce: cmake -DAINB=build-train/bin/ainb -DOUT=/tmp/t -DSRC=. -P tests/training_only.cmake
if(NOT EXISTS ${AINB})
  message(FATAL_ERROR "${AINB} is missing: run scripts/build.sh --training-only (scripts/test.sh does)")
endif()
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

function(run_ainb)
  execute_process(COMMAND ${AINB} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 600)
  set(rc ${rc} PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

run_ainb(--help)
foreach(cmd train info)
  if(NOT out MATCHES "\n  ${cmd} ")
    message(FATAL_ERROR "training-only ainb --help lacks '${cmd}':\n${out}")
  endif()
endforeach()
foreach(cmd predict render convert eval bench)
  if(out MATCHES "\n  ${cmd} ")
    message(FATAL_ERROR "training-only ainb offers '${cmd}', which needs the full build:\n${out}")
  endif()
endforeach()

run_ainb(train vae --device cuda --out ${OUT}/x.safetensors)
string(STRIP "${err}" err)
if(rc EQUAL 0 OR NOT err MATCHES "^ainb: error: --device cuda: .*without CUDA" OR err MATCHES "\n")
  message(FATAL_ERROR "--device cuda: expected one line naming the missing CUDA, got rc=${rc}: ${err}")
endif()
run_ainb(train mdm --device tpu --out ${OUT}/x.safetensors)
if(rc EQUAL 0 OR NOT err MATCHES "unknown device")
  message(FATAL_ERROR "--device tpu: expected 'unknown device', got rc=${rc}: ${err}")
endif()

run_ainb(info ${SRC}/tests/fuzz/corpus/bvh/walk2.bvh)
if(NOT rc EQUAL 0 OR NOT out MATCHES "frames")
  message(FATAL_ERROR "training-only ainb info on a BVH failed (rc=${rc}): ${out} ${err}")
endif()
file(WRITE ${OUT}/clip.npz "not really")
run_ainb(info ${OUT}/clip.npz)
if(rc EQUAL 0 OR NOT err MATCHES "reads BVH clips only")
  message(FATAL_ERROR "training-only ainb on .npz: expected 'reads BVH clips only', got rc=${rc}: ${err}")
endif()

# Training from an exported file (the GPU machine's path to the data).
include(${CMAKE_CURRENT_LIST_DIR}/shared_data.cmake)
ainb_require_shared_data()
run_ainb(train --export-windows ${OUT}/bandai.ainbtd --data ${DATA})
if(NOT rc EQUAL 0 OR NOT out MATCHES "clips")
  message(FATAL_ERROR "train --export-windows failed (rc=${rc}): ${out} ${err}")
endif()
run_ainb(train mdm --data ${OUT}/bandai.ainbtd --out ${OUT}/mdm.safetensors --max-steps 2 --max-windows 64 --batch 32
         --threads 2 --dim 32 --layers 1 --ffn 64 --device cpu)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/mdm.safetensors OR NOT EXISTS ${OUT}/mdm.safetensors.md)
  message(FATAL_ERROR "training from the exported file failed (rc=${rc}): ${out} ${err}")
endif()
file(READ ${OUT}/mdm.safetensors.md card)
if(NOT card MATCHES "bandai.ainbtd" OR NOT card MATCHES "CPU threads")
  message(FATAL_ERROR "the card does not name the exported data and the device:\n${card}")
endif()
message(STATUS "training-only ainb: train/info only, BVH only, --device refused in one line, trained from ${OUT}/bandai.ainbtd")
