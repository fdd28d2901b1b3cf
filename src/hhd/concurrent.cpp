#include "hhd/concurrent.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace gh::hhd {

void run_concurrently(int workers, std::size_t count, const std::function<void(std::size_t)>& task) {
  if (workers <= 1 || count <= 1) {
    for (std::size_t k = 0; k < count; ++k) task(k);
    return;
  }
  std::vector<std::exception_ptr> errors(count);
  {
    std::atomic<std::size_t> next{0};
    auto work = [&] {
#ifdef _OPENMP
      omp_set_num_threads(1);
#endif
      for (std::size_t k; (k = next.fetch_add(1)) < count;) {
        try {
          task(k);
        } catch (...) {
          errors[k] = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work);
#ifdef _OPENMP
    const int saved = omp_get_max_threads();
#endif
    work();
#ifdef _OPENMP
    omp_set_num_threads(saved);
#endif
    for (auto& t : pool) t.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace gh::hhd
