# Planner settings for `posh bench` (docs/design.md §9). Read by default when `posh bench` runs
# from the repository root; `--config FILE` picks another file, `--no-config` none.
#
# Entries:
#   shared:   parameters applied to every graph planner (POSH, GPMP2, GPMPGraph). The paper
#             keeps the safety distance and the obstacle cost weight equal for all algorithms.
#   PLANNER:  parameters of one registered planner (POSH, GPMP2, GPMPGraph, RRTXstatic,
#             RRTstar, RRTConnect, BITstar, InformedRRTstar, PRMstar), applied after `shared`.
#   VARIANT:  {planner: PLANNER, ...}: a named copy of a planner with some parameters changed,
#             selected with --planners VARIANT (e.g. the paper's Table III, N_I = 2 / 4 / 6). It
#             gets `shared`, then its planner's entry, then its own values.
# Command-line `--set key=value` (every selected planner that has `key`) and
# `--set PLANNER.key=value` (one planner) are applied last.
# Every key must be a parameter the planner declares (`posh params` lists the graph planners'
# parameters with their ranges); an unknown key (the error lists the
# planner's parameters) or a rejected value is an error naming this file and line.
#
# The values below are starting points; tune them on the scenes and record the final ones here.

shared:
  safety_distance: 0.5    # epsilon [m]: clearance beyond the robot radius the obstacle cost wants
  obstacle_sigma: 0.1     # sigma_obs [m]: obstacle factor std dev (smoothness vs. avoidance)
  prediction: constant_velocity  # none (the paper) | constant_velocity | oracle (ceiling only)
  fallback: evade         # infeasible plan whose next step would collide: evade instead
  fallback_margin: 0.1    # [m] an infeasible plan step keeping less predicted clearance may be replaced
  evade_directions: 16    # evade: stopping points in 16 directions compete with the gradient ascent
  arrival: earliest       # fixed = at the horizon (the paper); earliest = as soon as safe, then hold
  arrival_slack: 1.1      # graph arrival / the earliest the planner's space-time search finds
  window: 10              # receding horizon [s]: farther goals are planned to a window end, rebuilt ahead

# The planners' own defaults, written out (a test checks that every value below equals the
# planner default, so `posh run`, `posh plan` and `posh bench` plan alike). Tuned together for
# every scene family on seeds the reported tables do not use (docs/benchmarks.md, "Settings for
# every family"), robot held to its max_speed, prediction=constant_velocity:
#   posh bench --family forest,passage,crossing --seeds 1000:1019 --runs 2   (120 episodes each)
# pooled success (N_I, R_I, Q_I, ellipse_ratio, keep_classes): (4, 0.5, 100, 0.6, 0) 71.7 %,
# (6, 0.75, 1000, 0.6, 0) 75.8 %, (6, 0.5, 10, 0.6, 0) 70.0 %, (6, 0.5, 100, 0.4, 0) 71.7 %,
# (4, 0.5, 100, 0.4, 0) 72.5 %, (6, 0.5, 100, 0.4, 1) 80.8 %; confirmed on seeds 1020:1039
# (60 episodes each): (6, 0.5, 100, 0.4, 1) 93.3 %, (6, 0.5, 100, 0.6, 1) 90.0 %,
# (6, 0.75, 1000, 0.6, 1) 80.0 %, (6, 0.5, 100, 0.4, 0) 78.3 %.
POSH:
  chains: 6                # N_I: chains of the factor graph
  interconnect_ratio: 0.5  # R_I in [0, 1]: ratio of interconnections between chains
  interconnect_noise: 100  # Q_I: GP prior noise scale of the interconnections, in [0.001, 1e6]
  ellipse_ratio: 0.4       # widest initial half-ellipse, fraction of half the start-goal distance
  keep_classes: 1          # grow chains in lost homotopy classes after each step
  search_regrowth: 1       # grown chains follow the space-time search's ways (design §4.3)
  switch_margin: 0.1       # class hysteresis: another homotopy class must be 10 % cheaper

GPMPGraph:
  chains: 6                # the full graph at t = 0, then only its best path (as GPMP2)
  interconnect_ratio: 0.5
  interconnect_noise: 100
  ellipse_ratio: 0.4

GPMP2: {}                 # one chain, straight-line initialisation; only `shared` applies

# Table III of the paper: POSH with 2, 4 and 6 chains (POSH itself is N_I = 6).
#   posh bench --scenes scenes/forest_*.yaml --planners POSH_N2,POSH_N4,POSH
POSH_N2: {planner: POSH, chains: 2}
POSH_N4: {planner: POSH, chains: 4}

# Prediction (planner parameter `prediction`): what the obstacle factors know of the future.
# constant_velocity (the default) extrapolates each obstacle from its pose and velocity now,
# which is what a robot can know; none is the paper's frozen view; oracle reads the true future
# poses and is only the ceiling of the tables. The _cv variants equal their planners.
#   posh bench --planners POSH_none,POSH,POSH_oracle,GPMP2_none,GPMP2,GPMP2_oracle
POSH_none: {planner: POSH, prediction: none}
GPMP2_none: {planner: GPMP2, prediction: none}
GPMPGraph_none: {planner: GPMPGraph, prediction: none}
POSH_cv: {planner: POSH, prediction: constant_velocity}
POSH_oracle: {planner: POSH, prediction: oracle}
GPMP2_cv: {planner: GPMP2, prediction: constant_velocity}
GPMP2_oracle: {planner: GPMP2, prediction: oracle}
GPMPGraph_cv: {planner: GPMPGraph, prediction: constant_velocity}
GPMPGraph_oracle: {planner: GPMPGraph, prediction: oracle}
