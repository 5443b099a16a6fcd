#include "irl/host/sparse_evaluation.hpp"

#include <cmath>
#include <cstddef>
#include <new>
#include <vector>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include "irl/solvers/policy_evaluation.hpp"

namespace irl::host {
namespace {

using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

template <class PolicyProbability>
Status Solve(const MdpView& mdp, std::span<const double> reward, PolicyProbability&& prob, std::span<double> values,
             const SparseEvaluationOptions& options, SparseEvaluationSummary* summary) {
  const auto n = static_cast<std::size_t>(mdp.num_states());
  if (reward.size() != mdp.sizes.rows() || values.size() != n) return Status::kInvalidArgument;
  if (!(mdp.discount < 1.0) || !(options.tolerance > 0.0) || options.max_iterations < 1) {
    return Status::kInvalidArgument;
  }
  try {
    std::vector<Eigen::Triplet<double, std::int64_t>> entries;
    entries.reserve(n + mdp.sizes.rows() * static_cast<std::size_t>(mdp.sizes.successors));
    Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      entries.emplace_back(s, s, 1.0);
      for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
        if (!mdp.IsApplicable(s, a)) continue;
        const double p = prob(s, a);
        if (p == 0.0) continue;
        b[s] += p * reward[mdp.Row(s, a)];
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          entries.emplace_back(s, mdp.Next(s, a, k), -mdp.discount * p * mdp.Probability(s, a, k));
        }
      }
    }
    Matrix system(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    system.setFromTriplets(entries.begin(), entries.end());  // sums repeated (s, s') entries
    Eigen::BiCGSTAB<Matrix, Eigen::DiagonalPreconditioner<double>> solver;
    solver.setTolerance(options.tolerance);
    solver.setMaxIterations(options.max_iterations);
    solver.compute(system);
    const Eigen::VectorXd x = solver.solve(b);
    SparseEvaluationSummary local;
    local.iterations = static_cast<int>(solver.iterations());
    local.relative_residual = solver.error();
    local.termination = solver.info() == Eigen::Success ? Termination::kConverged : Termination::kIterationLimit;
    if (summary != nullptr) *summary = local;
    for (std::size_t s = 0; s < n; ++s) {
      values[s] = x[static_cast<Eigen::Index>(s)];
      if (!std::isfinite(values[s])) return Status::kNumericalFailure;
    }
    // BiCGSTAB can stall or break down where Gauss-Seidel would not: say so, not kOk.
    return local.termination == Termination::kConverged ? Status::kOk : Status::kNumericalFailure;
  } catch (const std::bad_alloc&) {
    return Status::kCapacityExceeded;
  }
}

}  // namespace

Status EvaluatePolicySparse(const MdpView& mdp, std::span<const double> reward, std::span<const double> policy,
                            std::span<double> values, const SparseEvaluationOptions& options,
                            SparseEvaluationSummary* summary) {
  IRL_RETURN_IF_ERROR(ValidateStochasticPolicy(mdp, policy));
  return Solve(
      mdp, reward, [&](std::int32_t s, std::int32_t a) { return policy[mdp.Row(s, a)]; }, values, options, summary);
}

Status EvaluatePolicySparse(const MdpView& mdp, std::span<const double> reward, std::span<const std::int32_t> policy,
                            std::span<double> values, const SparseEvaluationOptions& options,
                            SparseEvaluationSummary* summary) {
  IRL_RETURN_IF_ERROR(ValidateDeterministicPolicy(mdp, policy));
  return Solve(
      mdp, reward,
      [&](std::int32_t s, std::int32_t a) { return policy[static_cast<std::size_t>(s)] == a ? 1.0 : 0.0; }, values,
      options, summary);
}

}  // namespace irl::host
