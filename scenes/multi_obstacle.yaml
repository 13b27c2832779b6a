# GPMP2's 2D MultiObstacleDataset (three boxes), static; start, goal and robot as in GPMP2's
# 2D point-robot example (radius 1.5 m, 10 s). GPMP2's example has no speed limit; going around
# the boxes from rest to rest in 10 s takes up to 3.4 m/s, so the robot may do 5 m/s.
name: multi_obstacle
workspace: {dimension: 2, lower: [-20, -10], upper: [20, 20]}
robot: {radius: 1.5, max_speed: 5.0}
start: [0.0, 0.0]
goal: [17.0, 14.0]
horizon: {duration: 10.0, dt: 0.5}
obstacles:
  - {name: box_right, shape: box, size: [5.0, 7.0], center: [12.0, 10.0]}
  - {name: box_left, shape: box, size: [10.0, 7.0], center: [-7.0, 10.0]}
  - {name: box_bottom, shape: box, size: [10.0, 5.0], center: [0.0, -5.0]}
