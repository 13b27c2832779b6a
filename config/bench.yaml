# Planner settings for `posh bench` (DESIGN.md section 9). Read by default when `posh bench` runs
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
# Every key must be a parameter the planner declares; an unknown key (the error lists the
# planner's parameters) or a rejected value is an error naming this file and line.
#
# The values below are starting points; tune them on the scenes and record the final ones here.

shared:
  safety_distance: 0.5    # epsilon [m]: clearance beyond the robot radius the obstacle cost wants
  obstacle_sigma: 0.1     # sigma_obs [m]: obstacle factor std dev (smoothness vs. avoidance)

POSH:
  chains: 4               # N_I: chains of the factor graph (the paper's sweet spot is 4)
  interconnect_ratio: 0.5 # R_I in [0, 1]: ratio of interconnections between chains
  interconnect_noise: 100 # Q_I: GP prior noise scale of the interconnections (> 0)

GPMPGraph:
  chains: 4               # the full graph at t = 0, then only its best path (as GPMP2)
  interconnect_ratio: 0.5
  interconnect_noise: 100

GPMP2: {}                 # one chain, straight-line initialisation; only `shared` applies

# Table III of the paper: POSH with 2 and 6 chains (POSH itself is N_I = 4).
#   posh bench --planners POSH_N2,POSH,POSH_N6
POSH_N2: {planner: POSH, chains: 2}
POSH_N6: {planner: POSH, chains: 6}
