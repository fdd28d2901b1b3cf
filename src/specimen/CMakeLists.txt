gh_module(specimen
  SOURCES packing.cpp grading.cpp generator.cpp config.cpp
  DEPS gh_core gh_dem)
