# The studio's scripted mode drives the real UI: load -> predict -> scrub ->
# compare -> export (glb whole and per segment, BVH, screenshot, filmstrip,
# session) -> validator; then the saved session reopens and re-predicts the
# same samples; then bad scripts fail with a message naming the line.
# WINDOW=1 runs in a GLFW window under Xvfb instead of OSMesa.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(ENV{AINB_STATE_DIR} ${OUT}/state)
if(WINDOW)
  # Our own X authority file: xvfb-run then makes no temporary directory,
  # whose removal can fail and turn the studio's exit code into 5 (seen
  # once in CI, on the missing-clip script).
  set(run xvfb-run -a -f ${OUT}/Xauthority -s "-screen 0 1280x720x24" ${STUDIO})
else()
  set(run ${STUDIO} --headless)
endif()
file(WRITE ${OUT}/smoke.txt "
load builtin
now 120
history 30
set action kick
set gait Walk
set samples 3
set steps 10
set turn 90
predict
frames 3
wait
expect_samples 3
select 1
compare inertialization
seek 75
frames 2
screenshot ${OUT}/studio.png
export_glb ${OUT}/sample.glb
export_glb ${OUT}/segments.glb segments
export_bvh ${OUT}/sample.bvh
filmstrip ${OUT}/filmstrip.png
save ${OUT}/session.json
retransition Jog
wait
chain bow Step
wait
expect_samples 3
export_glb ${OUT}/chain.glb
")
execute_process(COMMAND ${run} --script ${OUT}/smoke.txt --stats ${OUT}/stats.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ainb-studio --script failed (${rc}): ${out} ${err}\nreproduce: ${STUDIO} --headless --script ${OUT}/smoke.txt")
endif()
foreach(f studio.png sample.glb segments.glb chain.glb sample.bvh filmstrip.png session.json stats.json)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "the scripted studio run did not write ${f}: ${out}")
  endif()
endforeach()
file(SIZE ${OUT}/studio.png png_size)
if(png_size LESS 50000)
  message(FATAL_ERROR "studio.png is suspiciously small (${png_size} bytes)")
endif()
file(READ ${OUT}/session.json session)
string(JSON has_pred GET "${session}" has_prediction)
string(JSON chosen GET "${session}" chosen_sample)
if(NOT has_pred OR NOT chosen EQUAL 1)
  message(FATAL_ERROR "session.json does not record the prediction and chosen sample: ${session}")
endif()
if(EXISTS ${SRC}/tools/gltf-validator/node_modules/gltf-validator)
  foreach(f sample.glb segments.glb chain.glb)
    execute_process(COMMAND node ${SRC}/tools/gltf-validator/validate.js ${OUT}/${f} RESULT_VARIABLE vrc OUTPUT_VARIABLE vout)
    if(NOT vrc EQUAL 0)
      message(FATAL_ERROR "${f} fails the glTF validator: ${vout}")
    endif()
  endforeach()
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "gltf-validator not installed")
endif()
# The exported glb reads back: source frames 0..120 (history), 40 transition
# and 60 target frames.
execute_process(COMMAND ${AINB} info ${OUT}/sample.glb RESULT_VARIABLE irc OUTPUT_VARIABLE iout ERROR_VARIABLE ierr)
if(NOT irc EQUAL 0 OR NOT iout MATCHES "frames +221 at 30 fps")
  message(FATAL_ERROR "ainb info cannot read the studio's glb (${irc}): ${iout} ${ierr}")
endif()

# Reopening the session re-runs the prediction with its seeds.
file(WRITE ${OUT}/reopen.txt "wait\nexpect_samples 3\nexpect_state done\nexport_glb ${OUT}/reopened.glb\n")
execute_process(COMMAND ${run} --session ${OUT}/session.json --script ${OUT}/reopen.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "reopening the session failed (${rc}): ${out} ${err}")
endif()
file(SHA256 ${OUT}/sample.glb h1)
file(SHA256 ${OUT}/reopened.glb h2)
if(NOT h1 STREQUAL h2)
  message(FATAL_ERROR "the reopened session's sample differs from the saved one (not deterministic)")
endif()

# A live target move (Ctrl+drag, here `place`): a sequence of ground points,
# each superseding the last job; only the transitions are regenerated with
# the real models, and the session it saves reopens to the same frames.
file(WRITE ${OUT}/move.txt "wait\nexpect_samples 3\nplace 1.5 4.0\nplace 1.8 4.2\nplace 2.0 4.5\nwait\nexpect_state done\nexport_glb ${OUT}/moved.glb\nsave ${OUT}/moved.json\n")
execute_process(COMMAND ${run} --session ${OUT}/session.json --script ${OUT}/move.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "moving the target failed (${rc}): ${out} ${err}\nreproduce: ${STUDIO} --headless --session ${OUT}/session.json --script ${OUT}/move.txt")
endif()
file(READ ${OUT}/moved.json moved)
string(JSON moved_auto GET "${moved}" auto_distance)
string(JSON moved_seed GET "${moved}" transition_seed)
file(SHA256 ${OUT}/moved.glb hm)
if(moved_auto OR moved_seed EQUAL 0 OR hm STREQUAL h1)
  message(FATAL_ERROR "the move did not change the placement and transitions: ${moved}")
endif()
file(WRITE ${OUT}/moved_reopen.txt "wait\nexpect_state done\nexport_glb ${OUT}/moved_reopened.glb\n")
execute_process(COMMAND ${run} --session ${OUT}/moved.json --script ${OUT}/moved_reopen.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
file(SHA256 ${OUT}/moved_reopened.glb hm2)
if(NOT rc EQUAL 0 OR NOT hm STREQUAL hm2)
  message(FATAL_ERROR "the moved session does not reopen to the same frames (${rc}): ${out} ${err}")
endif()

# The foot lock (on by default) changes what is shown and exported; off, the
# export is the models' raw frames, and the session records the choice.
file(WRITE ${OUT}/raw.txt "wait\nexpect_samples 3\nset foot_lock off\nexport_glb ${OUT}/raw.glb\nsave ${OUT}/raw_session.json\n")
execute_process(COMMAND ${run} --session ${OUT}/session.json --script ${OUT}/raw.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "set foot_lock off failed (${rc}): ${out} ${err}")
endif()
file(SHA256 ${OUT}/raw.glb h3)
file(READ ${OUT}/raw_session.json raw_session)
string(JSON raw_lock GET "${raw_session}" foot_lock)
if(h3 STREQUAL h1 OR raw_lock)
  message(FATAL_ERROR "foot_lock off should export the raw frames and be saved (lock: ${raw_lock})")
endif()

# Bad scripts: a message naming the file and line, exit code 1, no crash.
file(WRITE ${OUT}/bad.txt "load builtin\nset gait Crawl\n")
execute_process(COMMAND ${run} --script ${OUT}/bad.txt RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 1 OR NOT err MATCHES "unknown gait 'Crawl'")
  message(FATAL_ERROR "a bad script should fail cleanly (${rc}): ${out} ${err}")
endif()
file(WRITE ${OUT}/missing.txt "load ${OUT}/no-such-clip.bvh\n")
execute_process(COMMAND ${run} --script ${OUT}/missing.txt RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 1 OR NOT err MATCHES "no-such-clip.bvh")
  message(FATAL_ERROR "a missing clip should fail cleanly naming the file (${rc}): ${out} ${err}")
endif()
# A job that fails in the worker fails the script, naming the cause: a
# session whose action the model does not know; a failed job the script
# expects (expect_state failed) does not.
string(JSON bad_session SET "${session}" action "\"nope\"")
file(WRITE ${OUT}/bad_session.json "${bad_session}")
file(WRITE ${OUT}/job.txt "wait\nexport_glb ${OUT}/never.glb\n")
execute_process(COMMAND ${run} --session ${OUT}/bad_session.json --script ${OUT}/job.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 1 OR NOT err MATCHES "job failed: unknown action 'nope'" OR EXISTS ${OUT}/never.glb)
  message(FATAL_ERROR "a failed job should fail the script naming the cause (${rc}): ${out} ${err}")
endif()
file(WRITE ${OUT}/job_expected.txt "wait\nexpect_state failed\n")
execute_process(COMMAND ${run} --session ${OUT}/bad_session.json --script ${OUT}/job_expected.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "expect_state failed should accept the failed job (${rc}): ${out} ${err}")
endif()
# A screenshot into a missing folder says so.
file(WRITE ${OUT}/shot.txt "load builtin\nscreenshot ${OUT}/no/such/dir/x.png\nframes 2\n")
execute_process(COMMAND ${run} --script ${OUT}/shot.txt RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(rc EQUAL 0 OR NOT err MATCHES "x.png")
  message(FATAL_ERROR "a screenshot into a missing folder should fail naming it (${rc}): ${out} ${err}")
endif()
message(STATUS "studio script smoke ok: ${out}")
