# The studio's scripted mode drives the real UI: load -> predict -> scrub ->
# compare -> export (glb whole and per segment, BVH, screenshot, filmstrip,
# session) -> validator; then the saved session reopens and re-predicts the
# same samples, a target move and a chain's last-stage move reopen as shown;
# then bad scripts fail with a message naming the line.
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
# Opens SESSION, lets its prediction re-run and exports NAME.glb; fails
# unless that is EXPECTED_GLB byte for byte (the frames that were shown).
function(expect_reopens session expected_glb name)
  file(WRITE ${OUT}/${name}.txt "wait\nexpect_state done\nexport_glb ${OUT}/${name}.glb\n")
  execute_process(COMMAND ${run} --session ${session} --script ${OUT}/${name}.txt
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
  file(SHA256 ${expected_glb} want)
  if(rc EQUAL 0)
    file(SHA256 ${OUT}/${name}.glb got)
  endif()
  if(NOT rc EQUAL 0 OR NOT want STREQUAL got)
    message(FATAL_ERROR "${session} does not reopen to the frames of ${expected_glb} (${rc}): ${out} ${err}\n"
                        "reproduce: ${STUDIO} --headless --session ${session} --script ${OUT}/${name}.txt")
  endif()
endfunction()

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
save ${OUT}/chain.json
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
expect_reopens(${OUT}/session.json ${OUT}/sample.glb reopened)
file(SHA256 ${OUT}/sample.glb h1)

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
expect_reopens(${OUT}/moved.json ${OUT}/moved.glb moved_reopened)

# A chain reopens to the frames it showed; its last stage moves live (`set
# turn`, as the Turn control), the first stage's placement is kept, and the
# moved chain reopens to the same frames too.
expect_reopens(${OUT}/chain.json ${OUT}/chain.glb chain_reopened)
file(SHA256 ${OUT}/chain.glb hc)
file(WRITE ${OUT}/chain_move.txt "wait\nset turn 30\nset distance 1.2\nwait\nexpect_state done\nexport_glb ${OUT}/chain_moved.glb\nsave ${OUT}/chain_moved.json\n")
execute_process(COMMAND ${run} --session ${OUT}/chain.json --script ${OUT}/chain_move.txt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "moving the chain's last stage failed (${rc}): ${out} ${err}\nreproduce: ${STUDIO} --headless --session ${OUT}/chain.json --script ${OUT}/chain_move.txt")
endif()
file(READ ${OUT}/chain_moved.json chain_moved)
string(JSON first_turn GET "${chain_moved}" turn_deg)
string(JSON last_turn GET "${chain_moved}" chain 0 turn_deg)
string(JSON last_seed GET "${chain_moved}" chain 0 transition_seed)
file(SHA256 ${OUT}/chain_moved.glb hcm)
if(NOT first_turn MATCHES "^90(\\.0*)?$" OR NOT last_turn MATCHES "^30(\\.0*)?$" OR last_seed EQUAL 0 OR hcm STREQUAL hc)
  message(FATAL_ERROR "the chain's last stage did not move alone: ${chain_moved}")
endif()
expect_reopens(${OUT}/chain_moved.json ${OUT}/chain_moved.glb chain_moved_reopened)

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
