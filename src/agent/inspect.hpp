#pragma once

// What a trained agent's replay says about its learning: how its actor relates to the actions
// stored (the explored and the demonstrated ones), how often behaviour cloning's filters would
// pass, how hard the critic pulls on the actor, and whether the actor sits at an action limit.
// `rampmerge inspect` prints it for a checkpoint (docs/training.md, "Inspecting a checkpoint").

#include <cstdint>

#include "agent/ddpg_agent.hpp"

namespace rampmerge::agent {

struct InspectOptions {
  // A stored action within this of 0 m/s^2 counts as coasting.
  double coast_mps2 = 0.25;
  // |u| at or above this (tanh units) counts as the actor at an action limit.
  double limit_u = 0.999;
  // Half-width of the central difference for dQ/du, m/s^2 (shrunk to stay inside the range).
  double dq_step_mps2 = 0.01;
};

// Shares are in [0, 1], or 0 when the set they are over is empty; u is an action in tanh units,
// (a - (a_max + a_min) / 2) / ((a_max - a_min) / 2).
struct Inspection {
  int64_t transitions = 0;     // in the replay
  int64_t demonstrations = 0;  // of which a teacher chose the action (train.demo_fraction)
  uint64_t updates = 0;
  double sigma_mps2 = 0.0;  // the exploration noise's std now

  double coast_share = 0.0;       // stored actions within coast_mps2 of 0
  double demo_coast_share = 0.0;  // the same over the demonstrations
  double mean_abs_action_mps2 = 0.0;
  double demo_mean_abs_action_mps2 = 0.0;

  double mean_actor_gap_u = 0.0;       // mean |mu(s) - a| over the replay, tanh units
  double demo_mean_actor_gap_u = 0.0;  // the same over the demonstrations
  // Over the demonstrations: the shares behaviour cloning's filters pass (learner.bc_filter):
  // q, Q(s, a) > Q(s, mu(s)); return, the critic target y > Q(s, mu(s)).
  double q_filter_pass = 0.0;
  double return_filter_pass = 0.0;

  // states where u(mu(s)) <= -limit_u (at a_min) and >= limit_u (at a_max): the freeze
  double actor_at_min_share = 0.0;
  double actor_at_max_share = 0.0;
  double mean_abs_dq_du = 0.0;  // |dQ/du| at mu(s), scaled reward units per tanh unit
  double median_abs_dq_du = 0.0;
};

// Every stored transition, in slot order (nothing is drawn, so it is the same on every call).
// Uses the agent's scratch; its parameters, replay and engines are left as they were.
Inspection inspect(DdpgAgent& agent, const InspectOptions& options = {});

}  // namespace rampmerge::agent
