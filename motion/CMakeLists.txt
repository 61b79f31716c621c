# motion/: skeletons, clips, kinematics, file formats, contacts, datasets.
# Pure C++ (GLM, libzip, nlohmann-json): no torch, no GL.
add_library(ainb_motion STATIC
  rotation.cpp skeleton.cpp clip.cpp kinematics.cpp contacts.cpp
  file_util.cpp bvh.cpp retarget.cpp npz.cpp builtin_clip.cpp import.cpp dataset.cpp
  gltf_export.cpp gltf_import.cpp join.cpp transitions.cpp foot_lock.cpp mirror.cpp)
target_include_directories(ainb_motion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ainb_motion PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE libzip::zip TinyGLTF::TinyGLTF)
target_compile_options(ainb_motion PRIVATE ${AINB_WARNINGS})
set_target_properties(ainb_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Lets tools built anywhere find ../shared/data next to this checkout.
set_source_files_properties(dataset.cpp PROPERTIES COMPILE_DEFINITIONS AINB_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
