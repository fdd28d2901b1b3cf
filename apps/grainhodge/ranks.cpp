// The commands' handling of an mpiexec job (command.hpp: on_ranks, said_by_rank_0).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "command.hpp"
#include "core/error.hpp"
#include "dem/mpi_domain.hpp"

namespace gh::cli {

void on_ranks(const std::function<void()>& claim, const std::function<void(int rank)>& work) {
  const dem::MpiSession mpi;
  std::exception_ptr refused;
  int claimed = 1;
  if (mpi.rank == 0) {
    try {
      claim();
    } catch (...) {
      refused = std::current_exception();
      claimed = 0;
    }
  }
  MPI_Bcast(&claimed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!claimed) {
    if (refused) std::rethrow_exception(refused);
    return;  // rank 0 reports it
  }
  try {
    work(mpi.rank);
  } catch (const Stopped&) {
    if (mpi.rank == 0) throw;
    throw QuietExit{exit_code::stopped};
  } catch (...) {
    if (mpi.rank != 0) std::this_thread::sleep_for(std::chrono::seconds(1));
    const int code = report_error(std::current_exception(), mpi.rank == 0 ? "grainhodge" : "grainhodge (rank " + std::to_string(mpi.rank) + ")");
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
  }
}

void said_by_rank_0(const std::function<void()>& callback) {
  try {
    callback();
  } catch (const QuietExit&) {
    throw;
  } catch (...) {
    if (dem::mpiexec_rank() != 0) throw QuietExit{describe_error(std::current_exception(), "").code};
    throw;
  }
}

}  // namespace gh::cli
