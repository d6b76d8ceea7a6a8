# Structure of the library itself (label structure): the include graph points
# one way (scripts/check_structure.py), and the math-core umbrella pulls in no
# sockets or threads.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_check ${PROJECT_SOURCE_DIR}/scripts/check_structure.py)
# A negative case passes only with a non-zero exit and the expected message.
set(_expect_failure Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.py)

add_test(NAME structure.include_order COMMAND Python3::Interpreter ${_check} ${PROJECT_SOURCE_DIR})
# The check must be able to fail: a fixture where loop/ includes safety/, and
# one with a folder that has no place in the room order.
add_test(NAME structure.detects_backward_include
         COMMAND ${_expect_failure} "'loop' includes rlc/safety/supervisor.hpp"
                 ${Python3_EXECUTABLE} ${_check} ${CMAKE_CURRENT_SOURCE_DIR}/violation)
add_test(NAME structure.detects_unplaced_folder
         COMMAND ${_expect_failure} "folder 'gadgets' has no place in the room order"
                 ${Python3_EXECUTABLE} ${_check} ${CMAKE_CURRENT_SOURCE_DIR}/unplaced)
set_tests_properties(structure.include_order structure.detects_backward_include
                     structure.detects_unplaced_folder PROPERTIES LABELS structure)

# <rlc/rlc.hpp> compiles warning-free on its own and pulls in neither
# <sys/socket.h> nor <pthread.h> (rlc::rlc is the math core); the check must
# be able to fail: the S7 umbrella (sockets) and the runner (threads) do.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_umbrella_flags -I${PROJECT_SOURCE_DIR}/include)
foreach(_dir IN LISTS _eigen_inc)
  list(APPEND _umbrella_flags -isystem ${_dir})
endforeach()
set(_umbrella ${PROJECT_SOURCE_DIR}/scripts/check_umbrella.py)
add_test(NAME structure.umbrella_core_only
  COMMAND Python3::Interpreter ${_umbrella} ${CMAKE_CXX_COMPILER} rlc/rlc.hpp -- ${_umbrella_flags})
add_test(NAME structure.umbrella_check_detects_sockets
  COMMAND ${_expect_failure} "s7_client.hpp includes <sys/socket.h>"
          ${Python3_EXECUTABLE} ${_umbrella} ${CMAKE_CXX_COMPILER} rlc/transport/s7/s7.hpp
          -- ${_umbrella_flags})
add_test(NAME structure.umbrella_check_detects_threads
  COMMAND ${_expect_failure} "fixed_rate_runner.hpp includes <pthread.h>"
          ${Python3_EXECUTABLE} ${_umbrella} ${CMAKE_CXX_COMPILER}
          rlc/runtime/fixed_rate_runner.hpp -- ${_umbrella_flags})
set_tests_properties(structure.umbrella_core_only structure.umbrella_check_detects_sockets
                     structure.umbrella_check_detects_threads PROPERTIES LABELS structure)
