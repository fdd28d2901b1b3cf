#pragma once
// The HHD's small thread pool: independent solves (the four systems of a 3D decomposition, the two
// halves of the null model's surrogates) side by side on the cores.
#include <cstddef>
#include <functional>

namespace gh::hhd {

// Runs task(k) for k = 0 … count − 1 on `workers` threads, the calling thread one of them; the
// next task goes to the first free worker. Each worker runs its OpenMP regions on one thread (the
// workers already fill the cores); the calling thread's OpenMP thread count is restored after. With
// one worker the tasks run in order on the calling thread, OpenMP left as it is, and the first
// exception stops them; with several, every task runs and the exception of the first failed task
// (in task order) is rethrown after all have finished.
void run_concurrently(int workers, std::size_t count, const std::function<void(std::size_t)>& task);

}  // namespace gh::hhd
