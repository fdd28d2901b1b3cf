#pragma once
// The contract every harness checks (issue 8): a reader given any bytes either returns or throws
// gh::InputError whose message names the file. Anything else is a bug that libFuzzer reports:
// another exception type escapes the harness (std::terminate), a crash or sanitizer report aborts,
// a hang trips -timeout. A message that does not name its file aborts here.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string_view>

#include "core/error.hpp"

namespace gh::fuzz {

inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

[[noreturn]] inline void bug(const char* what, const char* detail) {
  std::fprintf(stderr, "fuzz: %s: %s\n", what, detail);
  std::abort();
}

// Runs `read`; true if it returned, false if it threw an InputError naming one of `sources`.
template <class Read>
bool accepts(Read&& read, std::initializer_list<std::string_view> sources) {
  try {
    read();
    return true;
  } catch (const gh::InputError& e) {
    const std::string_view m = e.what();
    for (const auto s : sources)
      if (m.find(s) != std::string_view::npos) return false;
    bug("InputError does not name the file", e.what());
  }
}

}  // namespace gh::fuzz
