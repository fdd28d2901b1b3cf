# File formats shared by the stages: the ParaView writer (XDMF + HDF5, xdmf.cpp) and the
# snapshot's columns and comment lines (snapshot_format.cpp). HDF5 is linked here only, so the
# DEM (gh_dem: gh_core only) does not link it.
gh_module(io
  SOURCES xdmf.cpp snapshot_format.cpp contacts_csv.cpp hhd_tables.cpp vortex_tables.cpp
  DEPS gh_core Eigen3::Eigen OpenMP::OpenMP_CXX)
enable_language(C)  # FindHDF5's C component checks its compiler wrapper with a C compile
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(gh_io PUBLIC HDF5::HDF5)  # public, so tests can read the files back
