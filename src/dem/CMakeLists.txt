# MPI (OpenMPI from Debian; its C API only) for the distributed step (mpi_domain.cpp, issue 21).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
gh_module(dem
  SOURCES spheres.cpp wall.cpp material_config.cpp neighbours.cpp engine.cpp engine_twist_spring.cpp checkpoint.cpp micromechanics.cpp
          decomposition.cpp domains.cpp mpi_domain.cpp
  DEPS gh_core Eigen3::Eigen OpenMP::OpenMP_CXX MPI::MPI_CXX)
