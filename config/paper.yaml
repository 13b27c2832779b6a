# The paper's protocol for `posh bench` (docs/benchmarks.md, "The paper's protocol"): the three
# planners as the paper ran them, without what this repository added beyond it (prediction,
# fallback, class keeping, class hysteresis, earliest arrival, space-time seeds;
# config/bench.yaml has those). Same format as
# config/bench.yaml (docs/design.md §9):
#   posh bench --config config/paper.yaml --scenes scenes/narrow_passage.yaml \
#       --planners POSH,GPMP2,GPMPGraph --runs 20
# tests/bench/test_paper_preset.cpp reads this file and checks the narrow passage's contrast;
# scripts/check_paper_preset.sh checks it and the forests (runs 0-19, about a minute).
#
# The paper gives N_I = 4 for POSH (Table II is Table III's N_I = 4 column) and says that the
# safety distance and sigma_obs are equal for all algorithms; it gives no values for epsilon,
# sigma_obs, R_I or Q_I. Those below were chosen on runs no reported table uses (narrow passage
# runs 100-119 and 200-239, the 13 forests runs 100-139), as docs/benchmarks.md records, and the
# narrow passage's outcome flips between about 0 and 100 % with small changes to any of them.
# Settings left out are the planner defaults (`posh params`), which the paper does not fix.

shared:
  prediction: none        # the paper plans against the obstacles where they are now (frozen SDF)
  fallback: none          # the paper follows its best plan, feasible or not
  safety_distance: 0.45   # epsilon [m], equal for all (the paper); chosen on runs 100-119
  obstacle_sigma: 0.1     # sigma_obs [m], equal for all (the paper); config/bench.yaml's value
  arrival: fixed          # the paper's graph reaches the goal at the horizon

POSH:
  chains: 4               # N_I = 4: the paper's POSH (Tables II and III)
  interconnect_ratio: 1.0 # R_I: every state interconnected; chosen on runs 100-119
  interconnect_noise: 100 # Q_I: the planner default
  ellipse_ratio: 0.4      # the planner default
  keep_classes: 0         # the paper's POSH only prunes; it never regrows lost classes
  switch_margin: 0        # the paper's A* takes the cheapest path every step, no hysteresis
  space_time_seeds: 0     # the paper's chains start on half-ellipses
  search_regrowth: 0      # nor does it grow chains from a space-time search

# GPMP-GRAPH as the paper sets it up: the full graph at t = 0, then only its best path. It gets
# POSH's graph, so the two differ only in what POSH keeps after t = 0.
GPMPGraph:
  chains: 4
  interconnect_ratio: 1.0
  interconnect_noise: 100
  ellipse_ratio: 0.4
  space_time_seeds: 0

GPMP2: {}                 # one chain, straight-line initialisation; only `shared` applies
