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

# N_I, R_I and Q_I were tuned per algorithm, as the paper does, on runs the reported tables do
# not use: `posh bench --scenes scenes/forest_*.yaml --first-run 100 --runs 10`, then the best
# candidates on `--first-run 200 --runs 20` (390 forest episodes per setting; docs/benchmarks.md).
# Held-out forest success, POSH: (N_I, R_I, Q_I) = (4, 0.5, 100) 28.2 %, (4, 0.75, 1000)
# 37.2 %, (6, 0.75, 1000) 40.8 %, (8, 0.75, 1000) 42.3 % (at twice the compute of 6);
# GPMPGraph: (4, 0.5, 100) 17.7 %, (4, 1.0, 1000) 23.8 %, (6, 1.0, 1000) 26.7 %, (8, 1.0, 1000)
# 20.5 %. Both use 6 chains.
POSH:
  chains: 6                # N_I: chains of the factor graph (the paper's sweet spot is 4)
  interconnect_ratio: 0.75 # R_I in [0, 1]: ratio of interconnections between chains
  interconnect_noise: 1000 # Q_I: GP prior noise scale of the interconnections, in [0.001, 1e6]

GPMPGraph:
  chains: 6                # the full graph at t = 0, then only its best path (as GPMP2)
  interconnect_ratio: 1.0
  interconnect_noise: 1000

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
