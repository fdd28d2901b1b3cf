find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per file tests/<stage>/test_<name>.cpp, so a stage's tests build and run alone
# (`ctest -L <stage>`). A stage's tests link only that stage's library (and what it depends on);
# tests in a folder that is not a stage (e.g. tests/cli) link the whole library.
file(GLOB_RECURSE gh_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${gh_test_sources})
  get_filename_component(stage ${src} DIRECTORY)
  get_filename_component(stage ${stage} NAME)
  get_filename_component(name ${src} NAME_WE)
  set(target ${stage}_${name})
  add_executable(${target} ${src})
  if(TARGET gh_${stage})
    target_link_libraries(${target} PRIVATE gh_${stage} GTest::gtest_main)
  else()
    target_link_libraries(${target} PRIVATE grainhodge GTest::gtest_main)
  endif()
  target_compile_definitions(${target} PRIVATE
    GH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GH_CLI_PATH="$<TARGET_FILE:grainhodge_cli>")
  gtest_discover_tests(${target} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${stage}
                       # ctest -j2 already fills the 2 cores: one OpenMP thread per test unless a
                       # test asks for more, else spinning threads oversubscribe the CPU.
                       ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endforeach()
