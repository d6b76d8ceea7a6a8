# MuJoCo as oracle and second plant (label mujoco). Optional: built only when
# MuJoCo's CMake package is found (Debian: libmujoco-dev).
find_package(mujoco QUIET)
if(NOT mujoco_FOUND OR NOT TARGET mujoco::mujoco)
  message(STATUS "rlc: MuJoCo not found - tests/mujoco skipped")
  return()
endif()

# Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ in the imported
# target's include directories without depending on libqhull-dev; CMake
# rejects a non-existent path there. Keep only the directories that exist
# (the headers we use live in <prefix>/include/mujoco).
get_target_property(_rlc_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_rlc_mj_inc_ok "")
foreach(_dir IN LISTS _rlc_mj_inc)
  if(EXISTS "${_dir}")
    list(APPEND _rlc_mj_inc_ok "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_rlc_mj_inc_ok}")

rlc_add_test(test_mujoco
  SOURCES test_leg.cpp test_ropes.cpp test_closed_loop.cpp
  LABELS mujoco
  LIBS mujoco::mujoco)
# The 20-cycle closed loop runs rlc's plant and MuJoCo's: optimise even in Debug
# (-O1: ~2 s instead of ~14 s; GCC 12 with -O2 and
# -fsanitize=address reports a false -Warray-bounds in std::sort inside
# cable/torque_polygon.hpp).
target_compile_options(test_mujoco PRIVATE -O1)
message(STATUS "rlc: MuJoCo ${mujoco_VERSION} found - tests/mujoco enabled")
