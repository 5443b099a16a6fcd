#pragma once
/// \file
/// The worlds of the experiments, one include: seeded random MDPs, the fugitive gridworld, ball
/// sorting and the patrol. Built on the core (irl/irl.hpp) and, like it, allocation-free with no
/// exceptions, RTTI or I/O; the core never includes this layer.

#include "irl/domains/ball_sorting.hpp"
#include "irl/domains/fugitive.hpp"
#include "irl/domains/patrol.hpp"
#include "irl/domains/patrol_dynamics.hpp"
#include "irl/domains/patrol_task.hpp"
#include "irl/domains/random_mdp.hpp"
