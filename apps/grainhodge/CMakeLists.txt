# The command-line program. Each subcommand lives in its own cmd_<name>.cpp and registers itself
# (see command.hpp), so adding a subcommand touches no other file.
file(GLOB gh_cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(grainhodge_cli main.cpp builtin_example.cpp ranks.cpp ${gh_cmd_sources})
set_target_properties(grainhodge_cli PROPERTIES OUTPUT_NAME grainhodge)
target_link_libraries(grainhodge_cli PRIVATE grainhodge CLI11::CLI11 OpenMP::OpenMP_CXX)

# jemalloc with transparent huge pages (allocator.cpp says why); off for sanitizer and fuzzing
# builds, whose allocators must stay in charge.
if(GH_JEMALLOC)
  target_sources(grainhodge_cli PRIVATE allocator.cpp)
  target_link_libraries(grainhodge_cli PRIVATE PkgConfig::jemalloc)
endif()

# The built-in example is the README's walk-through: the two small example files, embedded at
# configure time (re-embedded when they change), so the two cannot drift apart.
set(gh_example_files ${PROJECT_SOURCE_DIR}/examples/specimen_small.toml ${PROJECT_SOURCE_DIR}/examples/plane_strain_small.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${gh_example_files})
list(GET gh_example_files 0 f)
file(READ ${f} GH_EXAMPLE_SPECIMEN)
list(GET gh_example_files 1 f)
file(READ ${f} GH_EXAMPLE_SCENARIO)
configure_file(builtin_example_files.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_example_files.hpp @ONLY)
target_include_directories(grainhodge_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
