# Vortex-structures from the HHD: the potential sampled on sections, persistent extrema (vortex
# centres), 3D vortex lines, and the stage's files. Plain Eigen arrays in, so it needs no HHD structs.
gh_module(vortices
  SOURCES sampling.cpp extrema.cpp lines.cpp io.cpp pipeline.cpp
  DEPS gh_core Eigen3::Eigen)
