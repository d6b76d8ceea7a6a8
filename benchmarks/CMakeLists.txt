find_package(benchmark REQUIRED)
# One executable, rlc_benchmarks; each component adds its source file here.
file(GLOB RLC_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bm_*.cpp)
if(RLC_BENCHMARK_SOURCES)
  add_executable(rlc_benchmarks ${RLC_BENCHMARK_SOURCES})
  target_link_libraries(rlc_benchmarks PRIVATE rlc::rlc rlc::session rlc_project_options
                        benchmark::benchmark_main)
  # Timings only mean something optimised, whatever the tree's build type.
  target_compile_options(rlc_benchmarks PRIVATE -O2)
  target_compile_definitions(rlc_benchmarks PRIVATE NDEBUG)
endif()
