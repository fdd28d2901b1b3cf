# Delaunay / regular (weighted) triangulations of node clouds with CGAL, exported as plain Eigen
# arrays (SimplexMesh). CGAL stays private to this module: its headers never leak to users.
find_package(CGAL REQUIRED)
gh_module(mesh
  SOURCES simplex_mesh.cpp triangulate.cpp quality.cpp structured.cpp
  DEPS gh_core Eigen3::Eigen OpenMP::OpenMP_CXX)
target_link_libraries(gh_mesh PRIVATE CGAL::CGAL)
