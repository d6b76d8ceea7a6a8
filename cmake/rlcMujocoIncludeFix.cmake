# Debian's libmujoco-dev 2.2.2 lists a non-existent /usr/include/libqhull_r/
# among mujoco::mujoco's include dirs, which CMake rejects: keep only the
# directories that exist (the headers rlc uses live in <prefix>/include/mujoco).
if(TARGET mujoco::mujoco)
  get_target_property(_rlc_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_rlc_mj_inc_ok "")
  foreach(_rlc_dir IN LISTS _rlc_mj_inc)
    if(EXISTS "${_rlc_dir}")
      list(APPEND _rlc_mj_inc_ok "${_rlc_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_rlc_mj_inc_ok}")
  unset(_rlc_mj_inc)
  unset(_rlc_mj_inc_ok)
endif()
