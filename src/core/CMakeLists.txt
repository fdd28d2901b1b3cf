gh_module(core
  SOURCES csv.cpp atomic_file.cpp json.cpp config.cpp archive.cpp output_dir.cpp guards.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
