# Examples: the library's front door. Each is one short file.
# rlc_add_example(<name> SOURCES a.cpp ... [LIBS lib ...])
function(rlc_add_example name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rlc::rlc rlc_project_options ${ARG_LIBS})
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gait_trajectory.cpp)
  rlc_add_example(gait_trajectory SOURCES gait_trajectory.cpp)
endif()
