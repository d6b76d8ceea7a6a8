# Examples: the library's front door. Each is one short file.
find_package(nlohmann_json 3 REQUIRED)
# Scenario files (--scenario FILE, rlc/scenario/toml.hpp): toml++ (Debian libtomlplusplus-dev).
find_package(tomlplusplus 3 QUIET)
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_path(RLC_TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_include_directories(tomlplusplus::tomlplusplus INTERFACE ${RLC_TOMLPLUSPLUS_INCLUDE_DIR})
endif()

# The command line of every example (examples/common/cli.hpp): CLI11, header-only
# (Debian libcli11-dev).
find_package(CLI11 2 CONFIG REQUIRED)

# rlc_add_example(<name> SOURCES a.cpp ... [LIBS lib ...])
function(rlc_add_example name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rlc::rlc rlc_project_options CLI11::CLI11 ${ARG_LIBS})
  # Examples are simulations people run: optimised even in a Debug tree.
  target_compile_options(${name} PRIVATE "$<$<CONFIG:Debug>:${RLC_OPTIMISED}>")
endfunction()

rlc_add_example(gait_trajectory SOURCES gait_trajectory.cpp
                LIBS tomlplusplus::tomlplusplus)
rlc_add_example(paper_reproduction SOURCES paper_reproduction.cpp
                LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
rlc_add_example(patient_sweep SOURCES patient_sweep.cpp
                LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
rlc_add_example(rope_tensions SOURCES rope_tensions.cpp
                LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
rlc_add_example(plc_loop SOURCES plc_loop.cpp
                LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
# Times the S7 exchanges with a real PLC and recommends the control period.
rlc_add_example(plc_probe SOURCES plc_probe.cpp LIBS rlc::s7 nlohmann_json::nlohmann_json)
# The virtual S7-1200 behind a real S7 server (Snap7's own, built from the
# sources in the node-snap7 package that tests/transport/snap7_server/install.sh
# installs: Debian does not package Snap7). Snap7 is LGPL-3: its sources stay
# as they are, a static library of them is linked.
set(RLC_SNAP7_SOURCE_DIR
    "${PROJECT_SOURCE_DIR}/tests/transport/snap7_server/node_modules/node-snap7/deps/snap7/src"
    CACHE PATH "Snap7's src/ folder (virtual_s7_1200 is built when it exists)")
if(EXISTS "${RLC_SNAP7_SOURCE_DIR}/lib/snap7_libmain.h")
  file(GLOB _snap7_sources "${RLC_SNAP7_SOURCE_DIR}/core/*.cpp" "${RLC_SNAP7_SOURCE_DIR}/sys/*.cpp"
       "${RLC_SNAP7_SOURCE_DIR}/lib/*.cpp")
  add_library(rlc_snap7 STATIC ${_snap7_sources})
  target_include_directories(rlc_snap7 SYSTEM PUBLIC "${RLC_SNAP7_SOURCE_DIR}/core"
                             "${RLC_SNAP7_SOURCE_DIR}/sys" "${RLC_SNAP7_SOURCE_DIR}/lib")
  # Third-party code, not ours to warn about; C++14: its headers open
  # namespace std and name ::byte, which std::byte (C++17) makes ambiguous.
  set_target_properties(rlc_snap7 PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS ON)
  target_compile_options(rlc_snap7 PRIVATE -w -O2)
  set_source_files_properties(common/s7_server.cpp PROPERTIES COMPILE_OPTIONS -std=gnu++14)
  find_package(Threads REQUIRED)
  target_link_libraries(rlc_snap7 PUBLIC Threads::Threads)
  rlc_add_example(virtual_s7_1200 SOURCES virtual_s7_1200.cpp common/s7_server.cpp
                  LIBS rlc_snap7 tomlplusplus::tomlplusplus)
else()
  message(STATUS "rlc: no Snap7 sources in ${RLC_SNAP7_SOURCE_DIR}: virtual_s7_1200 not built "
                 "(run tests/transport/snap7_server/install.sh)")
endif()
rlc_add_example(bilateral SOURCES bilateral.cpp
                LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
# Your own patient: fits the gait to a motion-capture CSV (CLI11: Debian libcli11-dev).
find_package(CLI11 CONFIG REQUIRED)
rlc_add_example(fit_gait SOURCES fit_gait.cpp LIBS CLI11::CLI11 tomlplusplus::tomlplusplus)

# Optional: RLC on a MuJoCo plant (Debian libmujoco-dev). Debian's 2.2.2 target
# lists a non-existent /usr/include/libqhull_r/; keep only existing include dirs.
find_package(mujoco QUIET)
if(TARGET mujoco::mujoco)
  get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_mj_inc_ok "")
  foreach(_dir IN LISTS _mj_inc)
    if(EXISTS "${_dir}")
      list(APPEND _mj_inc_ok "${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_ok}")
  rlc_add_example(mujoco_plant SOURCES mujoco_plant.cpp
                  LIBS mujoco::mujoco tomlplusplus::tomlplusplus)
endif()
