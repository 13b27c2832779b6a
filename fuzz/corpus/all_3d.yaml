name: hall_3d
workspace: {dimension: 3, lower: [0, 0, 0], upper: [20, 20, 8]}
robot: {radius: 0.5}
start: [2, 2, 2]
goal: [18, 18, 4]
horizon: {duration: 12, dt: 0.5}
obstacles:
  - {name: pillar, shape: cylinder, radius: 1, length: 8, center: [7, 7, 4]}
  - {name: beam, shape: box, size: [10, 1, 1], center: [10, 10, 3], rpy: [0.1, 0.2, -0.785398]}
  - {name: pipe, shape: capsule, radius: 0.5, length: 6, center: [6, 14, 3], rpy: [1.570796, 0, 0]}
  - {name: ball, shape: sphere, radius: 1.2, center: [10, 4, 3], motion: {type: waypoints, points: [[10, 16, 5], [4, 10, 3]], speed: 1.5}}
  - {name: drone, shape: sphere, radius: 0.8, center: [16, 12, 5], motion: {type: random_acceleration, initial_velocity: [-0.5, 0.3, 0.1], max_acceleration: 0.5, max_speed: 1.0}}
