# libFuzzer harnesses, one per reader of user data (docs/reliability.md). Only with
# -DGH_BUILD_FUZZ=ON and clang; see fuzz/README.md for how to run them.
#
# gh_fuzz(NAME LIBS...): fuzz_NAME from fuzz_NAME.cpp, seeded from fuzz/seeds/NAME/.
function(gh_fuzz name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

gh_fuzz(csv gh_core)
gh_fuzz(config gh_core)
gh_fuzz(scenario gh_scenario)
gh_fuzz(packing gh_specimen)
gh_fuzz(lammps_dump gh_specimen)
gh_fuzz(yade_text gh_specimen)
gh_fuzz(id_csv gh_specimen)
gh_fuzz(extrema gh_io)
gh_fuzz(lines gh_io)
gh_fuzz(hhd_potential gh_io)
gh_fuzz(snapshot gh_analysis)
# The HHD input reader alone: linking gh_hhd would pull in CGAL, hypre and MPI for one CSV parser.
gh_fuzz(hhd_input gh_io)
target_sources(fuzz_hhd_input PRIVATE ${PROJECT_SOURCE_DIR}/src/hhd/input.cpp)
