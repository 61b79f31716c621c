cmake_minimum_required(VERSION 3.22)
project(ainb_studio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AINB_WITH_TORCH "Build ml/ (LibTorch) and everything that needs it" ON)
option(AINB_WITH_GL "Build renderer/ and the studio (OpenGL, GLFW, OSMesa)" ON)
option(AINB_FUZZ "Build libFuzzer harnesses for the readers (needs clang)" OFF)
option(AINB_BUILD_TESTS "Build the GoogleTest suite" ON)
# Training where the desktop libraries are not (a GPU machine): motion/, ml/
# and an `ainb` with train and info only, against any LibTorch 1.13-2.x
# (-DTorch_DIR=...). Needs LibTorch, liblzma and the header-only GLM,
# nlohmann-json and CLI11; no GL, GLFW, ImGui, OSMesa, tinygltf, stb, libzip
# or cairo. scripts/train_gpu.sh builds and runs it.
option(AINB_TRAINING_ONLY "Build only motion/, ml/ and a training-only ainb (train, info)" OFF)
if(AINB_TRAINING_ONLY)
  set(AINB_WITH_TORCH ON)
  set(AINB_WITH_GL OFF)
  set(AINB_BUILD_TESTS OFF)
  add_compile_definitions(AINB_TRAINING_ONLY)
endif()

# Warnings on for our code; third-party headers come in as SYSTEM.
set(AINB_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)

find_package(nlohmann_json REQUIRED)
find_package(glm REQUIRED)
if(NOT AINB_TRAINING_ONLY)
  find_package(libzip REQUIRED)
  find_package(TinyGLTF REQUIRED)
endif()

if(AINB_TRAINING_ONLY)
  # Built against any LibTorch (a PyTorch wheel's need not use libstdc++'s
  # default ABI), every library is compiled with LibTorch's flags, so
  # motion/'s strings and vectors are the ones ml/ hands to LibTorch.
  # (Debian's LibTorch uses the default: the full build needs no flag.)
  find_package(Torch REQUIRED)
  set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${TORCH_CXX_FLAGS}")
endif()
add_subdirectory(motion)
if(AINB_WITH_TORCH)
  add_subdirectory(ml)
endif()
if(AINB_WITH_GL)
  add_subdirectory(renderer)
endif()
if(AINB_WITH_TORCH AND (AINB_WITH_GL OR AINB_TRAINING_ONLY))
  add_subdirectory(app)
endif()
if(AINB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(AINB_BUILD_TESTS AND AINB_WITH_TORCH AND AINB_WITH_GL)
  enable_testing()
  add_subdirectory(tests)
endif()
