cmake_minimum_required(VERSION 3.20)
project(grainhodge VERSION 0.1.0 LANGUAGES CXX)

# The pipeline is the architecture: each stage below is a small static library with its own
# CMakeLists.txt, and `grainhodge::grainhodge` bundles them all for programs and tests.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GH_NATIVE "Optimise for this machine's CPU (-march=native); off gives a portable binary" OFF)
set(GH_ARCH "" CACHE STRING "Target a CPU level, e.g. x86-64-v3 (AVX2+FMA): -march=<value>; empty: portable")
option(GH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GH_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(GH_JEMALLOC "Link the grainhodge program with jemalloc backed by transparent huge pages (apps/grainhodge/allocator.cpp)" ON)
option(GH_BUILD_PYTHON "Build the Python module grainhodge (pybind11; python/, docs/python.md)" ON)
option(GH_BUILD_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; docs/reliability.md)" OFF)
if(GH_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GH_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
if(GH_BUILD_PYTHON)
  # Debian's /usr/bin/python3 and its numpy, not whichever python3 comes first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 REQUIRED CONFIG)
  # The module is a shared object that links the stage libraries: they are compiled as position-
  # independent code. -fno-semantic-interposition keeps calls between our own functions direct
  # (as in an executable), so the DEM loop compiles as it did (docs/performance.md measures it).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(GH_SANITIZE OR GH_BUILD_FUZZ)
  set(GH_JEMALLOC OFF)  # the sanitizers bring their own allocator
endif()
if(GH_JEMALLOC)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(jemalloc REQUIRED IMPORTED_TARGET jemalloc)
endif()

# Flags for our own code only (third-party headers are included as SYSTEM by their targets).
add_library(gh_flags INTERFACE)
target_compile_options(gh_flags INTERFACE -Wall -Wextra -Wpedantic)
# No errno from sqrt: lets the compiler emit a bare sqrtsd (results are unchanged).
target_compile_options(gh_flags INTERFACE -fno-math-errno)
if(GH_BUILD_PYTHON)
  target_compile_options(gh_flags INTERFACE -fno-semantic-interposition)
endif()
target_compile_options(gh_flags INTERFACE $<$<CONFIG:Release>:-O3>)
# Every multiply and add rounded as written: GCC otherwise fuses them into FMA wherever a CPU level
# with FMA is targeted (GH_NATIVE, GH_ARCH), differently in the contact law's one-contact and SIMD
# code, so the two would part in the last bit (tests/dem/test_contact_lanes.cpp). With it such a
# build computes the portable build's numbers. No effect on the portable build (no FMA there).
target_compile_options(gh_flags INTERFACE -ffp-contract=off)
if(GH_NATIVE)
  target_compile_options(gh_flags INTERFACE -march=native)
elseif(GH_ARCH)
  target_compile_options(gh_flags INTERFACE -march=${GH_ARCH})
endif()
if(GH_SANITIZE)
  target_compile_options(gh_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(gh_flags INTERFACE -fsanitize=address,undefined)
endif()
if(GH_BUILD_FUZZ)
  # Coverage feedback for libFuzzer in every library the harnesses reach, and the sanitizers whose
  # reports are the bugs we fuzz for. The harnesses themselves link -fsanitize=fuzzer (fuzz/).
  target_compile_options(gh_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                                            -fno-omit-frame-pointer -g)
  target_link_options(gh_flags INTERFACE -fsanitize=address,undefined)
endif()
target_compile_definitions(gh_flags INTERFACE GH_VERSION="${PROJECT_VERSION}")
target_include_directories(gh_flags INTERFACE ${PROJECT_SOURCE_DIR}/src)

# gh_module(NAME SOURCES... DEPS ...): one pipeline stage as a static library gh_NAME.
function(gh_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(gh_${name} STATIC ${M_SOURCES})
  target_link_libraries(gh_${name} PUBLIC gh_flags ${M_DEPS})
  set_property(GLOBAL APPEND PROPERTY GH_MODULES gh_${name})
endfunction()

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/dem)
add_subdirectory(src/specimen)
add_subdirectory(src/scenario)
add_subdirectory(src/mesh)
add_subdirectory(src/hhd)
add_subdirectory(src/vortices)
add_subdirectory(src/analysis)

get_property(gh_all_modules GLOBAL PROPERTY GH_MODULES)
add_library(grainhodge INTERFACE)
target_link_libraries(grainhodge INTERFACE ${gh_all_modules})
add_library(grainhodge::grainhodge ALIAS grainhodge)

add_subdirectory(apps/grainhodge)
if(GH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --install build --prefix DIR`: the program, the report script where the program looks for
# it (<bin>/../share/grainhodge/report.py), the examples with the packing they refer to (same
# relative paths as in the repository), README and LICENSE. Tested by tests/cli/test_install.cpp.
include(GNUInstallDirs)
install(TARGETS grainhodge_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES scripts/report.py scripts/paraview_render.py DESTINATION ${CMAKE_INSTALL_DATADIR}/grainhodge)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/grainhodge/examples)
install(FILES tests/data/packing_10k.csv DESTINATION ${CMAKE_INSTALL_DATADIR}/grainhodge/tests/data)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(GH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GH_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
