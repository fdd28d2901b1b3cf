find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per file tests/<stage>/test_<name>.cpp, so a stage's tests build and run alone
# (`ctest -L <stage>`). A stage's tests link only that stage's library (and what it depends on);
# tests in a folder that is not a stage (e.g. tests/cli) link the whole library.
# target=gtest filter of its slow tests (docs/architecture.md, "Tests": 10 s or more on one core).
set(gh_slow_tests
    "vortices_test_calibrated=CalibratedDetection.*"
    "cli_test_quickstart=*"
    "cli_test_readme=*"
    "reliability_test_reader_robustness=ReaderRobustness.RandomCorruptionsOfValidFiles"
    "analysis_test_report_cli=ReportCli.DrawsEveryFigureOfASyntheticRun"
    "cli_test_paraview=*"
    "scenario_test_passive_wall=PassiveWall.FrictionlessWallGivesRankinesPassiveCoefficient")

set(gh_test_properties "")
# Timeouts scale for slower builds (sanitizers: scripts/sanitize.sh sets 20).
set(GH_TEST_TIMEOUT_SCALE 1 CACHE STRING "multiplier of the per-test timeouts (180 s fast, 1200 s slow)")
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
    GH_CLI_PATH="$<TARGET_FILE:grainhodge_cli>"
    GH_BUILD_DIR="${PROJECT_BINARY_DIR}")
  # Labels fast / slow (`ctest -L fast`: under two minutes on 2 cores) and a timeout per test, so
  # a test that hangs fails. The slow ones (10 s or more on one core) are named in gh_slow_tests.
  set(slow_filter "")
  foreach(entry ${gh_slow_tests})
    string(REPLACE "=" ";" entry "${entry}")
    list(GET entry 0 entry_target)
    list(GET entry 1 entry_filter)
    if(entry_target STREQUAL target)
      set(slow_filter "${entry_filter}")
    endif()
  endforeach()
  if(slow_filter)
    gtest_discover_tests(${target} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60 TEST_FILTER "${slow_filter}"
                         TEST_LIST ${target}_slow)
    gtest_discover_tests(${target} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow_filter}"
                         TEST_LIST ${target}_fast)
  else()
    gtest_discover_tests(${target} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60 TEST_LIST ${target}_fast)
  endif()
  # The properties are set by a script that ctest reads after the discovered tests: list values
  # (two labels, two variables) cannot pass through gtest_discover_tests' PROPERTIES. ctest -j2
  # already fills the 2 cores: one OpenMP thread per test unless a test asks for more, else spinning
  # threads oversubscribe the CPU.
  foreach(speed fast slow)
    if(speed STREQUAL "fast")
      math(EXPR timeout "180 * ${GH_TEST_TIMEOUT_SCALE}")
    else()
      math(EXPR timeout "1200 * ${GH_TEST_TIMEOUT_SCALE}")
    endif()
    string(APPEND gh_test_properties
           "foreach(name IN LISTS ${target}_${speed})\n"
           "  set_tests_properties(\"\${name}\" PROPERTIES LABELS \"${stage};${speed}\" TIMEOUT ${timeout}\n"
           "                       ENVIRONMENT \"OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive\")\n"
           "endforeach()\n")
  endforeach()
endforeach()

# The distributed step on MPI (tests/mpi/domain_ranks.cpp; issue 21): one program run by mpiexec
# with 1, 2, 3, 4 and 8 ranks (--oversubscribe: more ranks than cores; a waiting rank yields its
# core, mpi_yield_when_idle, else 3 ranks on 2 busy cores took 65 s instead of 15). Running as root
# (a CI container) needs OpenMPI's two documented variables.
find_program(GH_MPIEXEC NAMES mpiexec REQUIRED)
add_executable(mpi_domain_ranks mpi/domain_ranks.cpp)
target_link_libraries(mpi_domain_ranks PRIVATE gh_dem GTest::gtest)
foreach(ranks 1 2 3 4 8)
  add_test(NAME mpi.MpiDomain.${ranks}_ranks
           COMMAND ${GH_MPIEXEC} -n ${ranks} --oversubscribe $<TARGET_FILE:mpi_domain_ranks>)
  math(EXPR timeout "180 * ${GH_TEST_TIMEOUT_SCALE}")
  set_tests_properties(mpi.MpiDomain.${ranks}_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT
    "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1")
endforeach()

# `mpiexec -n 2 grainhodge bench`: the CLI splits the run into two ranks and rank 0 reports them.
add_test(NAME mpi.Cli.BenchOnTwoRanks
         COMMAND ${GH_MPIEXEC} -n 2 --oversubscribe $<TARGET_FILE:grainhodge_cli> --threads 1 bench
                 --packing ${PROJECT_SOURCE_DIR}/tests/data/packing_10k.csv --steps 20)
set_tests_properties(mpi.Cli.BenchOnTwoRanks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
  PASS_REGULAR_EXPRESSION "ranks=2 threads_per_rank=1.*ghosts: [1-9][0-9]* .*particle-steps/s: [0-9]"
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1")

# `mpiexec -n N grainhodge run` (tests/mpi/run_on_ranks.sh): a plane strain test with the membrane
# and one with servo walls on 1, 2, 3, 4 and 8 ranks, byte for byte the test run in one process
# (one reference per boundary, a fixture); and a run stopped by SIGTERM on 4 ranks, resumed on 3.
set(gh_mpi_env "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1")
set(gh_run_on_ranks bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_on_ranks.sh $<TARGET_FILE:grainhodge_cli> ${GH_MPIEXEC}
    ${CMAKE_CURRENT_BINARY_DIR}/mpi_run)
math(EXPR timeout "300 * ${GH_TEST_TIMEOUT_SCALE}")
foreach(boundary membrane servo_walls)
  add_test(NAME mpi.Run.${boundary}.reference COMMAND ${gh_run_on_ranks} ${boundary} reference)
  set_tests_properties(mpi.Run.${boundary}.reference PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
    FIXTURES_SETUP mpi_run_${boundary} ENVIRONMENT "${gh_mpi_env}")
  foreach(ranks 1 2 3 4 8)
    add_test(NAME mpi.Run.${boundary}.${ranks}_ranks COMMAND ${gh_run_on_ranks} ${boundary} ranks ${ranks})
    set_tests_properties(mpi.Run.${boundary}.${ranks}_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
      FIXTURES_REQUIRED mpi_run_${boundary} ENVIRONMENT "${gh_mpi_env}")
  endforeach()
endforeach()
add_test(NAME mpi.Run.planar.3_ranks COMMAND ${gh_run_on_ranks} membrane planar 3)
set_tests_properties(mpi.Run.planar.3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}")
add_test(NAME mpi.Run.membrane.energy_3_ranks COMMAND ${gh_run_on_ranks} membrane energy 3)
set_tests_properties(mpi.Run.membrane.energy_3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}")
foreach(variant guided triaxial)
  add_test(NAME mpi.Run.membrane.${variant}_3_ranks COMMAND ${gh_run_on_ranks} membrane ${variant} 3)
  set_tests_properties(mpi.Run.membrane.${variant}_3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}")
endforeach()
# The 2D passive wall test on ranks: a plane wall on 3, a wall of driven grains on 4; each also
# stopped while pushing and resumed on 2 ranks.
add_test(NAME mpi.Run.passive.plane_3_ranks COMMAND ${gh_run_on_ranks} plane passive 3)
set_tests_properties(mpi.Run.passive.plane_3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)
add_test(NAME mpi.Run.passive.grains_4_ranks COMMAND ${gh_run_on_ranks} grains passive 4)
set_tests_properties(mpi.Run.passive.grains_4_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)
add_test(NAME mpi.Run.refusals COMMAND ${gh_run_on_ranks} servo_walls refusals)
set_tests_properties(mpi.Run.refusals PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}")
add_test(NAME mpi.Run.membrane.stopped_on_4_resumed_on_3 COMMAND ${gh_run_on_ranks} membrane resume 4 3)
set_tests_properties(mpi.Run.membrane.stopped_on_4_resumed_on_3 PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
  FIXTURES_REQUIRED mpi_run_membrane ENVIRONMENT "${gh_mpi_env}")

# `mpiexec -n N grainhodge specimen` (tests/mpi/specimen_on_ranks.sh): the small example specimen
# on 1, 2, 3, 4 and 8 ranks and the 2D layer on 3, byte for byte the generation in one process; the
# small one opened (compaction.opening_strain) on 3; a failing generation on 3 ranks. Each takes
# both cores of a 2-core machine (PROCESSORS 2): a generation's 13 000 steps wait in several
# collectives each, and beside a compute-bound process every wait costs a time slice (measured: 45–190 s
# instead of 5–10 s for 2–8 ranks).
set(gh_specimen_on_ranks bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/specimen_on_ranks.sh $<TARGET_FILE:grainhodge_cli> ${GH_MPIEXEC}
    ${CMAKE_CURRENT_BINARY_DIR}/mpi_specimen)
foreach(example small 2d)
  set(config ${PROJECT_SOURCE_DIR}/examples/specimen_${example}.toml)
  add_test(NAME mpi.Specimen.${example}.reference COMMAND ${gh_specimen_on_ranks} ${config} reference)
  set_tests_properties(mpi.Specimen.${example}.reference PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
    FIXTURES_SETUP mpi_specimen_${example} ENVIRONMENT "${gh_mpi_env}")
endforeach()
foreach(ranks 1 2 3 4 8)
  add_test(NAME mpi.Specimen.small.${ranks}_ranks COMMAND ${gh_specimen_on_ranks} ${PROJECT_SOURCE_DIR}/examples/specimen_small.toml ranks ${ranks})
  set_tests_properties(mpi.Specimen.small.${ranks}_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
    FIXTURES_REQUIRED mpi_specimen_small ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)
endforeach()
add_test(NAME mpi.Specimen.2d.3_ranks COMMAND ${gh_specimen_on_ranks} ${PROJECT_SOURCE_DIR}/examples/specimen_2d.toml ranks 3)
set_tests_properties(mpi.Specimen.2d.3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout}
  FIXTURES_REQUIRED mpi_specimen_2d ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)
add_test(NAME mpi.Specimen.small.opened_3_ranks COMMAND ${gh_specimen_on_ranks} ${PROJECT_SOURCE_DIR}/examples/specimen_small.toml opened 3)
set_tests_properties(mpi.Specimen.small.opened_3_ranks PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)
add_test(NAME mpi.Specimen.small.failure COMMAND ${gh_specimen_on_ranks} ${PROJECT_SOURCE_DIR}/examples/specimen_small.toml failure 3)
set_tests_properties(mpi.Specimen.small.failure PROPERTIES LABELS "mpi;fast" TIMEOUT ${timeout} ENVIRONMENT "${gh_mpi_env}" PROCESSORS 2)

file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gh_test_properties.cmake "${gh_test_properties}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/gh_test_properties.cmake)

# The Python module's tests (pytest, tests/python/test_*.py; docs/python.md): one ctest entry per
# file, with the module on PYTHONPATH, the CLI and the C++ reference program to compare against.
if(GH_BUILD_PYTHON)
  add_executable(python_reference python/reference.cpp)
  target_link_libraries(python_reference PRIVATE grainhodge)
  file(GLOB gh_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t ${gh_python_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    math(EXPR timeout "300 * ${GH_TEST_TIMEOUT_SCALE}")
    set_tests_properties(python.${name} PROPERTIES LABELS "python;fast" TIMEOUT ${timeout} ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GH_CLI=$<TARGET_FILE:grainhodge_cli>;GH_PYTHON_REFERENCE=$<TARGET_FILE:python_reference>;GH_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  endforeach()
endif()
