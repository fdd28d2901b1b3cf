#include "io/hhd_tables.hpp"

namespace gh::io {

std::vector<std::string> node_columns(int dim) {
  return dim == 3 ? std::vector<std::string>{"x", "y", "z", "u", "vx", "vy", "vz", "virtual"}
                  : std::vector<std::string>{"x", "y", "u", "v", "virtual"};
}

std::vector<std::string> cell_columns(int dim) {
  std::vector<std::string> cols;
  const char* axes = "xyz";
  for (int k = 0; k <= dim; ++k) cols.push_back(std::string(1, 'n').append(std::to_string(k)));
  cols.push_back(cell_measure_name(dim));
  for (const char* part : {"xi", "gradu", "curlv", "h"})
    for (int a = 0; a < dim; ++a) {
      std::string name = part;
      name += '_';
      name += axes[a];
      cols.push_back(std::move(name));
    }
  return cols;
}

std::vector<std::string> null_columns(long surrogates) {
  std::vector<std::string> cols = {"node"};
  for (long k = 0; k < surrogates; ++k) cols.push_back(std::string(1, 's').append(std::to_string(k)));
  return cols;
}

}  // namespace gh::io
