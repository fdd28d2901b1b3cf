gh_module(dem
  SOURCES spheres.cpp wall.cpp material_config.cpp neighbours.cpp engine.cpp engine_twist_spring.cpp checkpoint.cpp micromechanics.cpp
          decomposition.cpp domains.cpp
  DEPS gh_core Eigen3::Eigen OpenMP::OpenMP_CXX)
