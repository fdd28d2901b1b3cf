gh_module(scenario
  SOURCES scenario.cpp lateral_boundary.cpp membrane.cpp output.cpp compression_test.cpp
  DEPS gh_core gh_dem gh_specimen)
