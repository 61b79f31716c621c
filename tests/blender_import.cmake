# Exports a prediction from the studio and imports it in Blender (headless):
# 24 bones, one skinned mesh, and the animation's frame range.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
file(WRITE ${OUT}/export.txt "load builtin\nset samples 1\nset steps 10\npredict\nwait\nexport_glb ${OUT}/sample.glb\nexport_bvh ${OUT}/sample.bvh\n")
execute_process(COMMAND ${STUDIO} --headless --script ${OUT}/export.txt RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "studio export failed (${rc}): ${out} ${err}")
endif()
foreach(f sample.glb sample.bvh)
  execute_process(COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1 --python ${SRC}/tests/blender_import.py
                          -- ${OUT}/${f} 24
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "Blender could not import the studio's ${f} (${rc}): ${out} ${err}\nreproduce: ${BLENDER} -b --factory-startup --python ${SRC}/tests/blender_import.py -- ${OUT}/${f} 24")
  endif()
  message(STATUS "${out}")
endforeach()
