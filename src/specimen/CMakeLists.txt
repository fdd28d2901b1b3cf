gh_module(specimen
  SOURCES packing.cpp grading.cpp generator.cpp config.cpp lammps_dump.cpp
  DEPS gh_core gh_dem)
