gh_module(specimen
  SOURCES packing.cpp grading.cpp generator.cpp config.cpp lammps_dump.cpp yade_text.cpp id_csv.cpp
  DEPS gh_core gh_io gh_dem)
