# The command-line program. Each subcommand lives in its own cmd_<name>.cpp and registers itself
# (see command.hpp), so adding a subcommand touches no other file.
file(GLOB gh_cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(grainhodge_cli main.cpp builtin_example.cpp ${gh_cmd_sources})
set_target_properties(grainhodge_cli PROPERTIES OUTPUT_NAME grainhodge)
target_link_libraries(grainhodge_cli PRIVATE grainhodge CLI11::CLI11 OpenMP::OpenMP_CXX)

# jemalloc with transparent huge pages (allocator.cpp says why); off for sanitizer and fuzzing
# builds, whose allocators must stay in charge.
if(GH_JEMALLOC)
  target_sources(grainhodge_cli PRIVATE allocator.cpp)
  target_link_libraries(grainhodge_cli PRIVATE PkgConfig::jemalloc)
endif()
