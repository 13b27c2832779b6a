# The paper's dynamic narrow passage (section IV-A), at the benchmark scale of docs/design.md §9.
# A front wall at y = 13 has two entrances (x in [7, 10] and [14, 17]) into a chamber whose back
# wall at y = 16 has one exit (x in [10.5, 13.5]). A 3 m guard patrols just in front of the front
# wall (1 m below it: too tight for the robot) at 1.5 m/s between the two entrances, sealing each
# in turn. It starts right of centre, so the plan that looks best at t = 0 goes left, and the
# guard reaches the left entrance when that plan does (t ~ 6 s).
name: narrow_passage
workspace: {dimension: 2, lower: [0, 0], upper: [24, 24]}
robot: {radius: 0.5, max_speed: 3.0}
start: [12.0, 1.5]
goal: [12.0, 22.5]
horizon: {duration: 15.0, dt: 0.5}
noise: {execution: 0.05, localization: 0.05}
seed: 7
obstacles:
  - {name: front_left, shape: box, size: [7.0, 1.0], center: [3.5, 13.0]}
  - {name: front_middle, shape: box, size: [4.0, 1.0], center: [12.0, 13.0]}
  - {name: front_right, shape: box, size: [7.0, 1.0], center: [20.5, 13.0]}
  - {name: back_left, shape: box, size: [10.5, 1.0], center: [5.25, 16.0]}
  - {name: back_right, shape: box, size: [10.5, 1.0], center: [18.75, 16.0]}
  - name: guard
    shape: box
    size: [3.0, 1.0]
    center: [13.0, 11.0]
    motion: {type: bounce, velocity: [1.5, 0.0], lower: [7.5, 11.0], upper: [16.5, 11.0]}
