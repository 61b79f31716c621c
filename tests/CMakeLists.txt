find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(motion_tests
  motion/test_rotation.cpp motion/test_clip_kinematics.cpp motion/test_contacts.cpp
  motion/test_bvh.cpp motion/test_retarget.cpp motion/test_npz.cpp motion/test_dataset.cpp
  motion/test_fuzz_regressions.cpp)
target_link_libraries(motion_tests PRIVATE ainb_motion GTest::gtest_main)

add_executable(renderer_tests renderer/test_body_camera.cpp renderer/test_golden.cpp)
target_link_libraries(renderer_tests PRIVATE ainb_renderer ainb_motion GTest::gtest_main)

add_executable(cli_tests cli/test_cli.cpp)
target_link_libraries(cli_tests PRIVATE ainb_motion GTest::gtest_main)
add_dependencies(cli_tests ainb ainb-studio)

foreach(t motion_tests renderer_tests cli_tests)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${t} PRIVATE AINB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AINB_BINARY_DIR="${PROJECT_BINARY_DIR}" AINB_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  target_compile_options(${t} PRIVATE ${AINB_WARNINGS})
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The studio shell opens (offscreen here) and exports a valid clip.
add_test(NAME studio.headless_smoke
  COMMAND ${CMAKE_COMMAND} -DSTUDIO=$<TARGET_FILE:ainb-studio> -DOUT=${PROJECT_BINARY_DIR}/test-scratch/studio
          -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/studio_smoke.cmake)
