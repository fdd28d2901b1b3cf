#include "hhd/solve.hpp"

#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <mpi.h>

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/ordered_sum.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace gh::hhd {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Debian's hypre is built against OpenMPI; a serial program runs as an MPI singleton (one rank,
// MPI_COMM_WORLD), initialised on first use and finalised at exit. Outside mpirun, OpenMPI's
// singleton start spawns a runtime daemon and probes network transports (≈0.4–0.7 s here); an
// isolated singleton with only the self transport starts in ≈0.15 s. Settings already in the
// environment win (setenv without overwrite). MPI_THREAD_MULTIPLE is asked for so that AMG solves
// can run in several threads at once (each on its own communicator); the level granted is returned.
int ensure_mpi() {
  static const int level = [] {
    int initialised = 0;
    MPI_Initialized(&initialised);
    int provided = MPI_THREAD_SINGLE;
    if (!initialised) {
      if (!std::getenv("OMPI_COMM_WORLD_SIZE")) {  // not launched by mpirun
        setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
        setenv("OMPI_MCA_btl", "self", 0);
        setenv("OMPI_MCA_pml", "ob1", 0);
      }
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
      std::atexit([] {
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (!finalised) MPI_Finalize();
      });
    } else {
      MPI_Query_thread(&provided);
    }
    HYPRE_Init();  // hypre's global handle, created here once rather than lazily in some thread
    return provided;
  }();
  return level;
}

// hypre has process-wide state that its setup phase touches (the random sequence of the PMIS/HMIS
// coarsening, its global handle and error flag): every create, setup and destroy of a hypre object
// holds this lock, so concurrent systems get the same hierarchies as sequential ones. Only the PCG
// solves, which touch their own objects only, run unlocked. CHOLMOD holds it throughout (its
// BLAS has its own threads).
std::mutex& library_lock() {
  static std::mutex m;
  return m;
}

void check_hypre(HYPRE_Int code, const char* what) {
  if (code != 0 && !HYPRE_CheckError(code, HYPRE_ERROR_CONV)) {
    char msg[256];
    HYPRE_DescribeError(code, msg);
    HYPRE_ClearAllErrors();
    throw RuntimeFailure(std::string("hypre ") + what + ": " + msg);
  }
  if (code != 0) HYPRE_ClearAllErrors();  // "did not converge" is judged from the residual below
}

}  // namespace

struct DirichletSolver::Backend {
  virtual ~Backend() = default;
  virtual Eigen::VectorXd solve(const Eigen::VectorXd& b, int& iterations) = 0;
  virtual Eigen::VectorXd precondition(const Eigen::VectorXd& b) = 0;
  virtual void set_tolerance(double) {}  // iterative backends only
  // A x with the backend's own copy of the matrix (the residual check needs no second copy).
  virtual Eigen::VectorXd apply(const Eigen::VectorXd& x) = 0;
};

namespace {

struct CholmodBackend final : DirichletSolver::Backend {
  Eigen::SparseMatrix<double> matrix;  // column major copy (the matrix is symmetric)
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
  explicit CholmodBackend(const SparseMatrix& a) : matrix(a) {
    const std::lock_guard<std::mutex> lock(library_lock());
    llt.compute(matrix);
    if (llt.info() != Eigen::Success) throw RuntimeFailure("CHOLMOD: the stiffness matrix is not positive definite");
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b, int& iterations) override {
    iterations = 0;
    const std::lock_guard<std::mutex> lock(library_lock());
    Eigen::VectorXd x = llt.solve(b);
    if (llt.info() != Eigen::Success) throw RuntimeFailure("CHOLMOD: solve failed");
    return x;
  }
  Eigen::VectorXd precondition(const Eigen::VectorXd& b) override {
    int iterations = 0;
    return solve(b, iterations);
  }
  Eigen::VectorXd apply(const Eigen::VectorXd& x) override { return matrix * x; }
};

struct HypreBackend final : DirichletSolver::Backend {
  HYPRE_IJMatrix ij = nullptr;
  HYPRE_ParCSRMatrix parcsr = nullptr;
  HYPRE_IJVector ij_b = nullptr, ij_x = nullptr;
  HYPRE_ParVector par_b = nullptr, par_x = nullptr;
  HYPRE_Solver amg = nullptr, pcg = nullptr;
  std::vector<HYPRE_BigInt> rows;
  MPI_Comm comm = MPI_COMM_NULL;  // own communicator: concurrent solves must not share one

  HypreBackend(const SparseMatrix& a, int dim, const SolverOptions& opt) {
    ensure_mpi();
    const std::lock_guard<std::mutex> lock(library_lock());
    try {
      build(a, dim, opt);
    } catch (...) {
      release();
      throw;
    }
  }
  void build(const SparseMatrix& a, int dim, const SolverOptions& opt) {
    MPI_Comm_dup(MPI_COMM_WORLD, &comm);
    const auto n = static_cast<HYPRE_BigInt>(a.rows());
    check_hypre(HYPRE_IJMatrixCreate(comm, 0, n - 1, 0, n - 1, &ij), "IJMatrixCreate");
    check_hypre(HYPRE_IJMatrixSetObjectType(ij, HYPRE_PARCSR), "IJMatrixSetObjectType");
    std::vector<HYPRE_Int> row_sizes(static_cast<std::size_t>(n));
    for (HYPRE_BigInt i = 0; i < n; ++i) row_sizes[static_cast<std::size_t>(i)] = a.outerIndexPtr()[i + 1] - a.outerIndexPtr()[i];
    // Diagonal-block row sizes given (one rank: there is no off-diagonal block), IJ writes the values
    // straight into the ParCSR arrays instead of an auxiliary row-wise copy: one copy of the matrix
    // fewer at the peak, and a faster assembly.
    const std::vector<HYPRE_Int> offd_sizes(static_cast<std::size_t>(n), 0);
    check_hypre(HYPRE_IJMatrixSetDiagOffdSizes(ij, row_sizes.data(), offd_sizes.data()), "IJMatrixSetDiagOffdSizes");
    check_hypre(HYPRE_IJMatrixInitialize(ij), "IJMatrixInitialize");
    rows.resize(static_cast<std::size_t>(n));
    std::iota(rows.begin(), rows.end(), HYPRE_BigInt{0});
    // One call with all rows: the CSR arrays go in as they are (HYPRE_BigInt and HYPRE_Int are int here).
    static_assert(sizeof(HYPRE_BigInt) == sizeof(int) && sizeof(HYPRE_Int) == sizeof(int) && sizeof(HYPRE_Real) == sizeof(double));
    check_hypre(HYPRE_IJMatrixSetValues(ij, static_cast<HYPRE_Int>(n), row_sizes.data(), rows.data(),
                                        reinterpret_cast<const HYPRE_BigInt*>(a.innerIndexPtr()), a.valuePtr()),
                "IJMatrixSetValues");
    check_hypre(HYPRE_IJMatrixAssemble(ij), "IJMatrixAssemble");
    void* object = nullptr;
    check_hypre(HYPRE_IJMatrixGetObject(ij, &object), "IJMatrixGetObject");
    parcsr = static_cast<HYPRE_ParCSRMatrix>(object);
    make_vector(ij_b, par_b, n);
    make_vector(ij_x, par_x, n);

    // BoomerAMG as a one-V-cycle preconditioner: HMIS (2D) / PMIS (3D) coarsening with extended+i
    // interpolation truncated to 4 entries (hypre's recommended setting for 2D/3D diffusion), l1
    // symmetric Gauss–Seidel smoothing; strong threshold 0.25 in 2D, 0.5 in 3D (hypre's advice for
    // 3D). PMIS skips HMIS's first, sequential Ruge–Stüben pass: in 3D the setups are ≈25 % cheaper
    // for 0–2 more iterations, and since the setups run one at a time (library_lock) that shortens
    // the solve stage (paper padding: 111–114 s against 116–125 s for the command; 56 000 nodes
    // 2.08 s against 2.18 s; docs/performance.md).
    check_hypre(HYPRE_BoomerAMGCreate(&amg), "BoomerAMGCreate");
    HYPRE_BoomerAMGSetCoarsenType(amg, dim == 3 ? 8 : 10);
    HYPRE_BoomerAMGSetInterpType(amg, 6);
    HYPRE_BoomerAMGSetPMaxElmts(amg, 4);
    HYPRE_BoomerAMGSetStrongThreshold(amg, dim == 3 ? 0.5 : 0.25);
    HYPRE_BoomerAMGSetRelaxType(amg, 8);
    HYPRE_BoomerAMGSetNumSweeps(amg, 1);
    HYPRE_BoomerAMGSetAggNumLevels(amg, dim == 3 ? 1 : 0);
    HYPRE_BoomerAMGSetMaxIter(amg, 1);
    HYPRE_BoomerAMGSetTol(amg, 0.0);
    HYPRE_BoomerAMGSetPrintLevel(amg, 0);
    check_hypre(HYPRE_ParCSRPCGCreate(comm, &pcg), "PCGCreate");
    HYPRE_PCGSetTol(pcg, opt.tolerance);
    HYPRE_PCGSetAbsoluteTol(pcg, 0.0);
    HYPRE_PCGSetMaxIter(pcg, opt.max_iterations);
    HYPRE_PCGSetTwoNorm(pcg, 1);
    HYPRE_PCGSetPrintLevel(pcg, 0);
    HYPRE_PCGSetPrecond(pcg, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                        reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg);
    // The AMG hierarchy is built here, once, and reused for every right-hand side.
    set_values(ij_b, std::vector<double>(static_cast<std::size_t>(n), 0.0).data());
    set_values(ij_x, std::vector<double>(static_cast<std::size_t>(n), 0.0).data());
    check_hypre(HYPRE_ParCSRPCGSetup(pcg, parcsr, par_b, par_x), "PCGSetup");
  }
  void make_vector(HYPRE_IJVector& v, HYPRE_ParVector& par, HYPRE_BigInt n) {
    check_hypre(HYPRE_IJVectorCreate(comm, 0, n - 1, &v), "IJVectorCreate");
    check_hypre(HYPRE_IJVectorSetObjectType(v, HYPRE_PARCSR), "IJVectorSetObjectType");
    check_hypre(HYPRE_IJVectorInitialize(v), "IJVectorInitialize");
    check_hypre(HYPRE_IJVectorAssemble(v), "IJVectorAssemble");
    void* object = nullptr;
    check_hypre(HYPRE_IJVectorGetObject(v, &object), "IJVectorGetObject");
    par = static_cast<HYPRE_ParVector>(object);
  }
  void set_values(HYPRE_IJVector v, const double* values) {
    check_hypre(HYPRE_IJVectorSetValues(v, static_cast<HYPRE_Int>(rows.size()), rows.data(), values), "IJVectorSetValues");
  }
  ~HypreBackend() override {
    const std::lock_guard<std::mutex> lock(library_lock());
    release();
  }
  void release() {
    if (pcg) HYPRE_ParCSRPCGDestroy(pcg);
    if (amg) HYPRE_BoomerAMGDestroy(amg);
    if (ij_b) HYPRE_IJVectorDestroy(ij_b);
    if (ij_x) HYPRE_IJVectorDestroy(ij_x);
    if (ij) HYPRE_IJMatrixDestroy(ij);
    pcg = amg = nullptr;
    ij_b = ij_x = nullptr;
    ij = nullptr;
    if (comm != MPI_COMM_NULL) MPI_Comm_free(&comm);
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b, int& iterations) override {
    set_values(ij_b, b.data());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
    set_values(ij_x, x.data());
    check_hypre(HYPRE_ParCSRPCGSolve(pcg, parcsr, par_b, par_x), "PCGSolve");
    HYPRE_Int its = 0;
    HYPRE_PCGGetNumIterations(pcg, &its);
    iterations = static_cast<int>(its);
    check_hypre(HYPRE_IJVectorGetValues(ij_x, static_cast<HYPRE_Int>(rows.size()), rows.data(), x.data()), "IJVectorGetValues");
    return x;
  }
  void set_tolerance(double tolerance) override { HYPRE_PCGSetTol(pcg, tolerance); }
  Eigen::VectorXd apply(const Eigen::VectorXd& x) override {
    set_values(ij_x, x.data());
    check_hypre(HYPRE_ParCSRMatrixMatvec(1.0, parcsr, par_x, 0.0, par_b), "ParCSRMatrixMatvec");
    Eigen::VectorXd y(x.size());
    check_hypre(HYPRE_IJVectorGetValues(ij_b, static_cast<HYPRE_Int>(rows.size()), rows.data(), y.data()), "IJVectorGetValues");
    return y;
  }
  Eigen::VectorXd precondition(const Eigen::VectorXd& b) override {
    // The hierarchy PCG set up, one V-cycle from zero (MaxIter 1, Tol 0): what PCG applies itself.
    set_values(ij_b, b.data());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
    set_values(ij_x, x.data());
    check_hypre(HYPRE_BoomerAMGSolve(amg, parcsr, par_b, par_x), "BoomerAMGSolve");
    check_hypre(HYPRE_IJVectorGetValues(ij_x, static_cast<HYPRE_Int>(rows.size()), rows.data(), x.data()), "IJVectorGetValues");
    return x;
  }
};

}  // namespace

bool uses_amg(const SolverOptions& options, Eigen::Index free_unknowns, int dim) {
  if (free_unknowns == 0 || options.kind == SolverKind::direct) return false;
  if (options.kind == SolverKind::amg) return true;
  return free_unknowns > (dim == 3 ? options.direct_limit_3d : options.direct_limit_2d);
}

int concurrent_systems(const SolverOptions& options, int systems, bool any_amg) {
  int n = options.concurrent_systems;
#ifdef _OPENMP
  if (n <= 0) n = omp_get_max_threads();
#endif
  n = std::clamp(n, 1, std::max(systems, 1));
  // CHOLMOD holds the library lock throughout, so only AMG systems gain from threads (and a
  // direct-only run need not start MPI). hypre's solves reduce over their own communicators from
  // several threads: that needs MPI_THREAD_MULTIPLE.
  if (!any_amg) return 1;
  if (n > 1 && ensure_mpi() < MPI_THREAD_MULTIPLE) n = 1;
  return n;
}

SparseMatrix reduce(const SparseMatrix& L, const Eigen::VectorXi& free_index, Eigen::Index free_count) {
  std::vector<int> rows_of(static_cast<std::size_t>(free_count));
  for (Eigen::Index i = 0; i < L.rows(); ++i)
    if (free_index(i) >= 0) rows_of[static_cast<std::size_t>(free_index(i))] = static_cast<int>(i);
  SparseMatrix a(free_count, free_count);
  std::vector<int> nnz(static_cast<std::size_t>(free_count) + 1, 0);
#pragma omp parallel for schedule(static)
  for (Eigen::Index r = 0; r < free_count; ++r) {
    int c = 0;
    for (SparseMatrix::InnerIterator it(L, rows_of[static_cast<std::size_t>(r)]); it; ++it) c += free_index(it.col()) >= 0;
    nnz[static_cast<std::size_t>(r) + 1] = c;
  }
  for (std::size_t r = 1; r < nnz.size(); ++r) nnz[r] += nnz[r - 1];
  a.resizeNonZeros(nnz.back());
  std::copy(nnz.begin(), nnz.end(), a.outerIndexPtr());
#pragma omp parallel for schedule(static)
  for (Eigen::Index r = 0; r < free_count; ++r) {
    int p = nnz[static_cast<std::size_t>(r)];
    // Columns stay sorted: free_index is increasing in the node index.
    for (SparseMatrix::InnerIterator it(L, rows_of[static_cast<std::size_t>(r)]); it; ++it) {
      const int c = free_index(it.col());
      if (c < 0) continue;
      a.innerIndexPtr()[p] = c;
      a.valuePtr()[p] = it.value();
      ++p;
    }
  }
  return a;
}

DirichletSolver::DirichletSolver(const SparseMatrix& L, const Mask& fixed,
                                 int dim, const SolverOptions& options)
    : options_(options) {
  const auto start = std::chrono::steady_clock::now();
  free_index_ = Eigen::VectorXi::Constant(L.rows(), -1);
  for (Eigen::Index i = 0; i < L.rows(); ++i)
    if (!fixed(i)) free_index_(i) = static_cast<int>(free_count_++);
  if (free_count_ == 0) {
    method_ = "none";
    return;
  }
  // The backends keep their own copies (CHOLMOD's column-major one, hypre's ParCSR): L_FF itself
  // is dropped here.
  const SparseMatrix reduced = reduce(L, free_index_, free_count_);
  if (!uses_amg(options, free_count_, dim)) {
    backend_ = std::make_unique<CholmodBackend>(reduced);
    method_ = "cholmod";
  } else {
    backend_ = std::make_unique<HypreBackend>(reduced, dim, options);
    method_ = "boomeramg-pcg";
  }
  setup_seconds_ = seconds_since(start);
}

DirichletSolver::~DirichletSolver() = default;

Eigen::VectorXd DirichletSolver::free_part(const Eigen::VectorXd& b) const {
  Eigen::VectorXd bf(free_count_);
  for (Eigen::Index i = 0; i < b.size(); ++i)
    if (free_index_(i) >= 0) bf(free_index_(i)) = b(i);
  return bf;
}

Eigen::VectorXd DirichletSolver::full_length(const Eigen::VectorXd& xf) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(free_index_.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (free_index_(i) >= 0) x(i) = xf(free_index_(i));
  return x;
}

Eigen::VectorXd DirichletSolver::precondition(const Eigen::VectorXd& b) {
  if (free_count_ == 0) return Eigen::VectorXd::Zero(b.size());
  return full_length(backend_->precondition(free_part(b)));
}

void DirichletSolver::set_tolerance(double tolerance) {
  if (!(tolerance > 0)) throw InputError("solver tolerance must be > 0");
  options_.tolerance = tolerance;
  if (backend_) backend_->set_tolerance(tolerance);
}

Eigen::VectorXd DirichletSolver::solve(const Eigen::VectorXd& b, const std::string& name, SolveReport* report) {
  const auto start = std::chrono::steady_clock::now();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  int iterations = 0;
  double residual = 0;
  if (free_count_ > 0) {
    const Eigen::VectorXd bf = free_part(b);
    const Eigen::VectorXd xf = backend_->solve(bf, iterations);
    const double bnorm = ordered_norm(bf);  // (Eigen's norm() follows the build's SIMD width)
    const Eigen::VectorXd ax = backend_->apply(xf);
    residual = bnorm > 0 ? ordered_norm(bf - ax) / bnorm : ordered_norm(ax);
    x = full_length(xf);
    if (method_ != "cholmod" && !(residual <= 100 * options_.tolerance))
      throw RuntimeFailure("AMG-PCG for " + name + " did not converge: relative residual " + std::to_string(residual) +
                           " after " + std::to_string(iterations) + " iterations");
  }
  if (report) {
    report->name = name;
    report->method = method_;
    report->unknowns = free_count_;
    report->iterations = iterations;
    report->relative_residual = residual;
    report->setup_seconds = setup_reported_ ? 0.0 : setup_seconds_;
    report->solve_seconds = seconds_since(start);
  }
  setup_reported_ = true;
  return x;
}

}  // namespace gh::hhd
