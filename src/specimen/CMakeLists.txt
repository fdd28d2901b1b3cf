gh_module(specimen
  SOURCES packing.cpp
  DEPS gh_core gh_dem)
