#pragma once
/// \file
/// Everything in the allocation-free core, for programs that want one include. The worlds of the
/// experiments (random MDPs, the fugitive grid, ball sorting, the patrol) are a layer above the
/// core: irl/domains/domains.hpp, target irl::domains.

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/core/text.hpp"
#include "irl/dynamics/dynamics.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/e_step.hpp"
#include "irl/learning/gibbs.hpp"
#include "irl/learning/hidden_data_em.hpp"
#include "irl/learning/irl_star.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/learning/optimizers.hpp"
#include "irl/learning/stochastic_m_step.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/metrics/metrics.hpp"
#include "irl/multi/interaction.hpp"
#include "irl/multi/joint_forward_backward.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/multi/multi_hidden_data_em.hpp"
#include "irl/solvers/policy_evaluation.hpp"
#include "irl/solvers/soft_value_iteration.hpp"
#include "irl/solvers/value_iteration.hpp"
#include "irl/solvers/visitation.hpp"
#include "irl/version.hpp"
