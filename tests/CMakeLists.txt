find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# Shared test support: the allocation counter (replaces global operator new) and
# expect_config_error (config_error.hpp).
add_library(rlc_test_support STATIC support/alloc_counter.cpp)
target_include_directories(rlc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(rlc_test_support PUBLIC rlc::rlc rlc_project_options GTest::gtest Threads::Threads)

include(GoogleTest)

# rlc_add_test(<name> SOURCES a.cpp ... [LABELS l ...] [LIBS lib ...] [PROPERTIES p v ...])
# One executable per component; every TEST() in it becomes one ctest test.
function(rlc_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rlc_test_support GTest::gtest_main ${ARG_LIBS})
  # gtest_discover_tests takes one value per property: the first label here,
  # all of them from an include file that runs after the discovered tests.
  list(GET ARG_LABELS 0 _first_label)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${_first_label}" ${ARG_PROPERTIES})
  list(LENGTH ARG_LABELS _count)
  if(_count GREATER 1)
    set(_labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    file(WRITE ${_labels_file}
         "set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_labels_file})
  endif()
endfunction()

# One folder per component, each with its own CMakeLists.txt.
foreach(component structure core trajectory basis learning control model sim cable transport virtual_plc loop safety session scenario bilateral mujoco examples fit_tool virtual_robot probe)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

# Packaging: install into a scratch prefix, then build and run an outside
# project against it with find_package(rlc 0.1 CONFIG REQUIRED COMPONENTS ...):
# one consumer per component this build has (RLC_COMPONENTS).
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/cmake_import/prefix)
set(_consumer ${CMAKE_CURRENT_BINARY_DIR}/cmake_import/build)
add_test(NAME packaging.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_prefix})
string(REPLACE ";" "," _components "${RLC_COMPONENTS}")
add_test(NAME packaging.consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/cmake_import -B ${_consumer}
          -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
          -DCMAKE_BUILD_TYPE=Release -DRLC_CONSUMER_COMPONENTS=${_components})
add_test(NAME packaging.consumer_build COMMAND ${CMAKE_COMMAND} --build ${_consumer})
add_test(NAME packaging.consumer_run COMMAND ${_consumer}/rlc_consumer)
foreach(component IN LISTS RLC_COMPONENTS)
  add_test(NAME packaging.consumer_run_${component} COMMAND ${_consumer}/rlc_consumer_${component})
  set_tests_properties(packaging.consumer_run_${component} PROPERTIES
    FIXTURES_REQUIRED rlc_consumer_built LABELS packaging)
endforeach()
set_tests_properties(packaging.install PROPERTIES FIXTURES_SETUP rlc_installed LABELS packaging)
set_tests_properties(packaging.consumer_configure PROPERTIES
  FIXTURES_REQUIRED rlc_installed FIXTURES_SETUP rlc_consumer_configured LABELS packaging)
set_tests_properties(packaging.consumer_build PROPERTIES
  FIXTURES_REQUIRED rlc_consumer_configured FIXTURES_SETUP rlc_consumer_built LABELS packaging)
set_tests_properties(packaging.consumer_run PROPERTIES
  FIXTURES_REQUIRED rlc_consumer_built LABELS packaging)
