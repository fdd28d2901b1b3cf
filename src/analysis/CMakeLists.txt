# Microstructure of snapshots (exact void ratio, rotation and coordination maps), shear zone
# detection and the precursor table (issue 6), plus the whole-run driver behind `grainhodge analyze`.
gh_module(analysis
  SOURCES sphere_box.cpp snapshot.cpp cell_maps.cpp shear_zone.cpp precursor.cpp micromechanics.cpp strain_field.cpp
          run_analysis.cpp report_script.cpp
  # gh_dem: the micromechanics' formulas; gh_mesh: the Delaunay cells of the strain field (the
  # vortex stage's extrema.csv is read through gh_io)
  DEPS gh_core gh_io gh_dem gh_mesh)
# Where `grainhodge report` finds scripts/report.py when it is not next to the executable.
set_source_files_properties(report_script.cpp PROPERTIES
  COMPILE_DEFINITIONS GH_REPORT_SCRIPT_SOURCE="${PROJECT_SOURCE_DIR}/scripts/report.py")
