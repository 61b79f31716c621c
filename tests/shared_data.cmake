# Included by the CMake test scripts that read the shared mocap: sets DATA
# to $AINB_DATA_DIR or ../shared/data/bandai-namco beside SRC; without it the
# test fails under CI and otherwise skips the rest of the including script.
macro(ainb_require_shared_data)
  set(DATA $ENV{AINB_DATA_DIR})
  if(NOT DATA)
    get_filename_component(DATA ${SRC}/../shared/data/bandai-namco ABSOLUTE)
  endif()
  if(NOT EXISTS ${DATA}/dataset-1)
    if(DEFINED ENV{CI})
      message(FATAL_ERROR "shared data missing under CI: ${DATA}")
    endif()
    message(STATUS "SKIPPED: shared data not found at ${DATA}")
    return()
  endif()
endmacro()
