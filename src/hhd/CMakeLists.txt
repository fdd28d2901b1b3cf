# Discrete Helmholtz–Hodge decomposition: P1 operators, Dirichlet solves (CHOLMOD / hypre
# BoomerAMG-PCG), virtual-node padding, diagnostics. hypre and CHOLMOD stay private to this module.
set(MPI_CXX_SKIP_MPICXX ON)  # hypre needs only the C API, usable from C++
find_package(MPI REQUIRED COMPONENTS CXX)
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
gh_module(hhd
  SOURCES concurrent.cpp operators.cpp solve.cpp padding.cpp affine.cpp field.cpp decompose.cpp output.cpp input.cpp
  DEPS gh_core gh_io gh_mesh Eigen3::Eigen OpenMP::OpenMP_CXX)
target_include_directories(gh_hhd SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR} ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(gh_hhd PRIVATE ${HYPRE_LIBRARY} ${CHOLMOD_LIBRARY} MPI::MPI_CXX)
