gh_module(core
  SOURCES csv.cpp atomic_file.cpp json.cpp config.cpp archive.cpp xdmf.cpp output_dir.cpp guards.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
# ParaView output (xdmf.cpp) through the HDF5 C library; public, so tests can read the files back.
enable_language(C)  # FindHDF5's C component checks its compiler wrapper with a C compile
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(gh_core PUBLIC HDF5::HDF5)
