#pragma once
/// Belos/Ifpack2 pressure solver: a Krylov solver of Trilinos Belos (default CG), preconditioned by Ifpack2 (default
/// RILUK, i.e. ILU(0) of the symmetric matrix), on a Tpetra::CrsMatrix of the symmetric positive definite pressure
/// system A p = b. Starts from the previous pressure (warm start); stops when ||b - A p|| <= tolerance ||b|| (Belos
/// "Implicit Residual Scaling" = "Norm of RHS", so a warm start does not tighten the test).
///
/// Solvers and preconditioners are chosen by Belos::SolverFactory and Ifpack2::Factory names (case-insensitive):
///   solver          CG (= PSEUDOBLOCK CG), BLOCK CG, MINRES, GMRES (= PSEUDOBLOCK GMRES, "Num Blocks" 50 here),
///                   BLOCK GMRES, TFQMR, BICGSTAB, FIXED POINT, ... (the factory's list is printed for a wrong name)
///   preconditioner  RILUK, ILUT, RELAXATION (Jacobi by default), CHEBYSHEV, DIAGONAL, ... (Ifpack2); MueLu
///                   (algebraic multigrid, its table `muelu:` passed through, checked on a probe matrix); or none
/// CG, MINRES and PCPG get the preconditioner on the left (they test the unpreconditioned residual), all others on
/// the right. The tables `belos:` and `ifpack2:` are passed unchanged as Teuchos::ParameterLists on top of the
/// plug-in's defaults; an integer where Trilinos declares a real is converted, unknown Belos keys are errors (Ifpack2
/// has no complete list of its keys, so a misspelt Ifpack2 key is ignored by Ifpack2).
///
/// Cost model: a new pattern (`pattern_id` changed) builds the Tpetra matrix from local arrays and runs the
/// preconditioner's initialize() (symbolic); otherwise the values are written in place into the local matrix and only
/// compute() (numeric) runs; MueLu builds its hierarchy for a new pattern and otherwise updates it
/// (ReuseTpetraPreconditioner, keeping what the muelu table's "reuse: type" says; MueLu's default "none" rebuilds).
///
/// Tpetra needs MPI and Kokkos initialised (Tpetra::ScopeGuard) before the first solver is built and finalised after
/// the last one is destroyed: the plug-in registers the run environment "tpetra" for that (see tpetra_environment).
/// One process is the tested set-up. Over several MPI processes every process passes the whole system; the rows are
/// split in contiguous blocks and every process gets the whole solution back.
///
/// Input:  pressure_solver: {type: belos, solver: CG, preconditioner: RILUK, tolerance: 1.0e-8, max_iterations: 2000,
///                           belos: {"Verbosity": 33}, ifpack2: {"fact: iluk level-of-fill": 1}}
///         pressure_solver: {type: belos, preconditioner: MueLu, muelu: {"reuse: type": RP}}
/// Limits: not converging within max_iterations, a Belos breakdown or a failed preconditioner is reported in SolveStats
///         (converged = false, message), never thrown. Kokkos Serial node only (values are written on the host).
/// References: Bavier, Hoemmen, Rajamanickam & Thornquist, Sci. Program. 20 (2012) 241-255 (Belos);
///             Prokopenko et al., Ifpack2 User's Guide 1.0, SAND2016-5338 (Ifpack2);
///             Berger-Vergiat et al., MueLu User's Guide, SAND2019-0537 (MueLu);
///             Vanek, Mandel & Brezina, Computing 56 (1996) 179-196 (smoothed aggregation);
///             Saad, Iterative Methods for Sparse Linear Systems, 2nd ed., SIAM 2003, ch. 10 (ILU(k)).
#include <memory>
#include <span>

#include "talus/params.hpp"
#include "talus/pressure_solver.hpp"

namespace talus::solver {

class BelosSolver final : public PressureSolver {
 public:
  static void declare(ParamDecl& decl);
  /// Checks the names and tables (InputError naming the valid choices); needs the "tpetra" environment.
  explicit BelosSolver(const Params& params);
  ~BelosSolver() override;

  bool solves_distributed_systems() const override { return true; }
  SolveStats solve(const SparseSystem& A, std::span<const Real> b, std::span<Real> x) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The "tpetra" run environment: a Tpetra::ScopeGuard (MPI_Init + Kokkos::initialize; it leaves alone an MPI or
/// Kokkos that is already initialised, and finalises only what it initialised). Returns an empty handle if Tpetra is
/// already initialised by someone else.
std::shared_ptr<void> tpetra_environment(int& argc, char**& argv);

}  // namespace talus::solver
