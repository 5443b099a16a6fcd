#pragma once
/// \file
/// Policy evaluation on the host with Eigen's sparse solvers: V^pi solves the sparse system
/// (I - discount P_pi) V = R_pi, which has S + S A K non-zeros, by BiCGSTAB with a diagonal
/// preconditioner. The matrix is strictly diagonally dominant by rows for discount < 1, so it is
/// non-singular and well conditioned away from discount 1; BiCGSTAB is not guaranteed to converge
/// as Gauss-Seidel is, and a run that does not reach its tolerance fails with kNumericalFailure.
/// It is an independent check on the core's dense elimination and Gauss-Seidel
/// (irl/solvers/policy_evaluation.hpp), and needs fewer iterations than Gauss-Seidel's sweeps for
/// discounts near 1. Allocates; nothing here throws.

#include <cstdint>
#include <span>

#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl::host {

struct SparseEvaluationOptions {
  double tolerance = 1e-13;  ///< BiCGSTAB's relative residual |b - A x| / |b|
  int max_iterations = 10000;
};

struct SparseEvaluationSummary {
  int iterations = 0;            ///< BiCGSTAB iterations
  double relative_residual = 0;  ///< at the answer
  Termination termination = Termination::kIterationLimit;
};

/// V^pi for a stochastic policy (S * A, pi(a | s)). Fails with kInvalidArgument (sizes, or
/// discount >= 1), a policy validation status, kCapacityExceeded (out of memory) or
/// kNumericalFailure (a non-finite answer, or BiCGSTAB short of its tolerance; `summary` says
/// how far it got).
[[nodiscard]] Status EvaluatePolicySparse(const MdpView& mdp, std::span<const double> reward,
                                          std::span<const double> policy, std::span<double> values,
                                          const SparseEvaluationOptions& options = {},
                                          SparseEvaluationSummary* summary = nullptr);

/// V^pi for a deterministic policy (an action per state), as above.
[[nodiscard]] Status EvaluatePolicySparse(const MdpView& mdp, std::span<const double> reward,
                                          std::span<const std::int32_t> policy, std::span<double> values,
                                          const SparseEvaluationOptions& options = {},
                                          SparseEvaluationSummary* summary = nullptr);

}  // namespace irl::host
