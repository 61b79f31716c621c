# motion/: skeletons, clips, kinematics, file formats, contacts, datasets.
# Pure C++ (GLM, libzip, liblzma, nlohmann-json): no torch, no GL.
set(AINB_MOTION_SOURCES
  rotation.cpp skeleton.cpp clip.cpp kinematics.cpp contacts.cpp contact_heights.cpp
  file_util.cpp bvh.cpp retarget.cpp builtin_clip.cpp import.cpp dataset.cpp
  join.cpp transitions.cpp foot_lock.cpp mirror.cpp training_data.cpp placement.cpp segment.cpp turn_warp.cpp tempo_warp.cpp)
# The formats only the desktop tool reads and writes (the training-only
# build leaves them out, and with them libzip and tinygltf).
if(NOT AINB_TRAINING_ONLY)
  list(APPEND AINB_MOTION_SOURCES npz.cpp gltf_export.cpp gltf_import.cpp)
endif()
add_library(ainb_motion STATIC ${AINB_MOTION_SOURCES})
find_package(LibLZMA REQUIRED)
target_include_directories(ainb_motion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ainb_motion PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE LibLZMA::LibLZMA)
if(NOT AINB_TRAINING_ONLY)
  target_link_libraries(ainb_motion PRIVATE libzip::zip TinyGLTF::TinyGLTF)
endif()
target_compile_options(ainb_motion PRIVATE ${AINB_WARNINGS})
set_target_properties(ainb_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Lets tools built anywhere find ../shared/data next to this checkout.
set_source_files_properties(dataset.cpp PROPERTIES COMPILE_DEFINITIONS AINB_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
