# app/: the `ainb` CLI and the `ainb-studio` GUI.
find_package(CLI11 REQUIRED)
add_executable(ainb cli/main.cpp cli/cmd_info.cpp cli/cmd_train.cpp)
target_link_libraries(ainb PRIVATE ainb_ml ainb_motion CLI11::CLI11)
target_compile_options(ainb PRIVATE ${AINB_WARNINGS})
set_target_properties(ainb PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(AINB_TRAINING_ONLY)
  return()  # no renderer, no studio
endif()
# The rest of the CLI: eval (its plots need cairo), convert, render, bench, predict.
target_sources(ainb PRIVATE cli/cmd_eval.cpp cli/eval_report.cpp cli/cmd_convert.cpp cli/cmd_render.cpp cli/cmd_bench.cpp cli/cmd_predict.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(ainb PRIVATE ainb_renderer PkgConfig::CAIRO)

# The studio's UI-free parts (playback, worker, session, script, document,
# prediction jobs, script runner): unit-tested without a window or GL.
add_library(ainb_studio_core STATIC studio/playback.cpp studio/session.cpp studio/script.cpp studio/document.cpp
            studio/prediction_jobs.cpp studio/script_runner.cpp)
target_include_directories(ainb_studio_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(ainb_studio_core PUBLIC ainb_ml ainb_renderer ainb_motion Threads::Threads)
target_compile_options(ainb_studio_core PRIVATE ${AINB_WARNINGS})

add_executable(ainb-studio studio/main.cpp studio/studio_app.cpp studio/studio_panels.cpp studio/studio_view.cpp)
target_link_libraries(ainb-studio PRIVATE ainb_studio_core ainb_ml ainb_renderer ainb_motion CLI11::CLI11)
target_compile_options(ainb-studio PRIVATE ${AINB_WARNINGS})
set_target_properties(ainb-studio PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
