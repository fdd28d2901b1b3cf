# Vortex-structures from the HHD: the potential sampled on sections, persistent extrema (vortex
# centres), 3D vortex lines, and the stage's files. Plain Eigen arrays in, so it needs no HHD structs.
gh_module(vortices
  SOURCES sampling.cpp extrema.cpp size.cpp calibration.cpp rotation.cpp coherence.cpp lines.cpp io.cpp pipeline.cpp
  DEPS gh_core gh_io Eigen3::Eigen)

# A stage's tests link only its own library (tests/CMakeLists.txt). Two of ours need more: the
# end-to-end test runs the HHD before this stage, and the CLI test runs the program. Their targets
# are created after this directory, hence the deferred call at the end of the top-level directory.
function(gh_vortices_test_extras)
  foreach(t vortices_test_hhd_end_to_end vortices_test_calibrated)
    if(TARGET ${t} AND TARGET gh_hhd)
      target_link_libraries(${t} PRIVATE gh_hhd)
    endif()
  endforeach()
  if(TARGET vortices_test_cli AND TARGET grainhodge_cli)
    add_dependencies(vortices_test_cli grainhodge_cli)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL gh_vortices_test_extras)
