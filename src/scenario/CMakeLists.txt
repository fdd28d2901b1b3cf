gh_module(scenario
  SOURCES scenario.cpp lateral_boundary.cpp membrane.cpp output.cpp snapshot_schedule.cpp timeseries.cpp watchdog.cpp
          run_checkpoint.cpp preflight.cpp import.cpp compression_test.cpp
          stop_signal.cpp passive_wall.cpp ranked_engine.cpp
  DEPS gh_core gh_io gh_dem gh_specimen)
