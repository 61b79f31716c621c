find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(motion_tests
  motion/test_rotation.cpp motion/test_clip_kinematics.cpp motion/test_contacts.cpp
  motion/test_bvh.cpp motion/test_retarget.cpp motion/test_npz.cpp motion/test_dataset.cpp
  motion/test_fuzz_regressions.cpp motion/test_transitions.cpp motion/test_gltf_import.cpp motion/test_foot_lock.cpp
  motion/test_mirror.cpp motion/test_file_util.cpp motion/test_training_data.cpp motion/test_contact_heights.cpp
  motion/test_placement.cpp motion/test_turn_warp.cpp motion/test_tempo_warp.cpp)
target_link_libraries(motion_tests PRIVATE ainb_motion GTest::gtest_main)

add_executable(renderer_tests renderer/test_body_camera.cpp renderer/test_golden.cpp renderer/test_filmstrip.cpp)
target_link_libraries(renderer_tests PRIVATE ainb_renderer ainb_motion GTest::gtest_main)

add_executable(ml_tests ml/test_vae.cpp ml/test_safetensors.cpp ml/test_mdm.cpp ml/test_predictor.cpp ml/test_torch_fk.cpp
  ml/test_kernels.cpp ml/test_device.cpp ml/test_windows.cpp ml/test_metrics.cpp ml/test_baselines.cpp ml/test_stats.cpp ml/test_eval_cell.cpp ml/test_eval_tables.cpp ml/test_contact_head.cpp ml/test_stance_root.cpp
  ml/test_distill_windows.cpp)
find_package(Torch REQUIRED)
target_include_directories(ml_tests SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(ml_tests PRIVATE ainb_ml ${TORCH_LIBRARIES} GTest::gtest_main)

add_executable(app_tests app/test_playback.cpp app/test_worker.cpp app/test_session.cpp app/test_document.cpp
  app/test_prediction_jobs.cpp app/test_script_runner.cpp)
target_link_libraries(app_tests PRIVATE ainb_studio_core GTest::gtest_main)

add_executable(cli_tests cli/test_cli.cpp)
target_link_libraries(cli_tests PRIVATE ainb_motion GTest::gtest_main)
add_dependencies(cli_tests ainb ainb-studio)

foreach(t motion_tests renderer_tests ml_tests app_tests cli_tests)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${t} PRIVATE AINB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AINB_BINARY_DIR="${PROJECT_BINARY_DIR}" AINB_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  target_compile_options(${t} PRIVATE ${AINB_WARNINGS})
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The studio opens (offscreen, and in a real window under Xvfb), renders and
# exports a valid clip.
add_test(NAME studio.headless_smoke
  COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/studio
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/studio_smoke.cmake)
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  add_test(NAME studio.window_smoke_xvfb
    COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/studio-window
            -DSRC=${PROJECT_SOURCE_DIR} -DWINDOW=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/studio_smoke.cmake)
endif()

# The scripted studio: load -> predict -> scrub -> export -> validator, on
# the shipped models, offscreen and in a window under Xvfb.
add_test(NAME studio.script_smoke
  COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DAINB=$<TARGET_FILE:ainb>
          -DOUT=${PROJECT_BINARY_DIR}/test-scratch/studio-script -DSRC=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/studio_script_smoke.cmake)
if(XVFB_RUN)
  add_test(NAME studio.script_smoke_xvfb
    COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DAINB=$<TARGET_FILE:ainb>
            -DOUT=${PROJECT_BINARY_DIR}/test-scratch/studio-script-window -DSRC=${PROJECT_SOURCE_DIR} -DWINDOW=1
            -P ${CMAKE_CURRENT_SOURCE_DIR}/studio_script_smoke.cmake)
endif()
# Blender imports the studio's export (bones, frame range) when it is installed.
find_program(BLENDER blender)
if(BLENDER)
  add_test(NAME studio.blender_import
    COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DBLENDER=${BLENDER}
            -DOUT=${PROJECT_BINARY_DIR}/test-scratch/blender -DSRC=${PROJECT_SOURCE_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/blender_import.cmake)
endif()

# `ainb predict` on the shipped models.
add_test(NAME cli.predict
  COMMAND ${CMAKE_COMMAND} -DAINB=$<TARGET_FILE:ainb> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/predict
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/predict_cli.cmake)

# `ainb eval` end to end on a few conditions.
add_test(NAME cli.eval
  COMMAND ${CMAKE_COMMAND} -DAINB=$<TARGET_FILE:ainb> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/eval
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/eval_cli.cmake)
set_tests_properties(cli.eval PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 900)

# `ainb render` on the built-in clip and a shared clip, in each mode.
add_test(NAME cli.render_modes
  COMMAND ${CMAKE_COMMAND} -DAINB=$<TARGET_FILE:ainb> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/render
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/render_modes.cmake)

# The SMPL .pkl -> .npz converter on a synthetic pickle, then the tool
# renders with the converted model.
find_program(SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SYSTEM_PYTHON3)
  add_test(NAME scripts.smpl_pkl_to_npz COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/smpl_script_test.py)
endif()

# scripts/build.sh propagates a failed build (a scratch project, stale binaries).
add_test(NAME scripts.build_failure_propagates
  COMMAND ${CMAKE_COMMAND} -DOUT=${PROJECT_BINARY_DIR}/test-scratch/build-script -DSRC=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_script.cmake)

# The training-only build (scripts/build.sh --training-only, which
# scripts/test.sh runs first): train and info only, BVH only, --device cuda
# refused in one line, and a real training run from the shared data.
add_test(NAME cli.training_only_build
  COMMAND ${CMAKE_COMMAND} -DAINB=${PROJECT_SOURCE_DIR}/build-train/bin/ainb -DOUT=${PROJECT_BINARY_DIR}/test-scratch/training-only
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/training_only.cmake)
