name: test_scene
workspace: {dimension: 2, lower: [0, 0], upper: [20, 20]}
robot: {radius: 0.5, max_speed: 3.0}
start: [1, 1]
goal: [19, 19]
horizon: {duration: 10.0, dt: 0.5}
noise: {execution: 0.05, localization: 0.05}
seed: 7
obstacles:
  - {name: wall, shape: box, size: [8, 1], center: [10, 10], angle: 0.1}
  - {name: disc, shape: circle, radius: 0.8, center: [5, 5]}
  - {name: tri, shape: polygon, vertices: [[12, 2], [14, 2], [13, 4]]}
  - name: guard
    shape: box
    size: [3, 1]
    center: [10, 14]
    motion: {type: bounce, velocity: [1.5, 0], lower: [6, 14], upper: [14, 14]}
  - name: tree
    shape: circle
    radius: 1.0
    center: [15, 8]
    motion: {type: random_acceleration, initial_velocity: [0.3, -0.2], max_acceleration: 0.5, max_speed: 1.0}
  - {name: walker, shape: circle, radius: 0.5, center: [3, 15], motion: {type: waypoints, points: [[6, 15], [6, 18]], speed: 1.0}}
