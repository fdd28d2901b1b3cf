find_package(benchmark REQUIRED)
# Google Benchmark micro-benchmarks of the kernels: bench/bench_<name>.cpp, one program each.
file(GLOB gh_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${gh_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE grainhodge benchmark::benchmark)
endforeach()
