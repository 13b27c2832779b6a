# A 3D scene: a sphere robot crossing a hall of pillars, beams and a moving ball.
name: pillars_3d
workspace: {dimension: 3, lower: [0, 0, 0], upper: [20, 20, 8]}
robot: {radius: 0.5, max_speed: 3.0}
start: [2.0, 2.0, 2.0]
goal: [18.0, 18.0, 4.0]
horizon: {duration: 12.0, dt: 0.5}
noise: {execution: 0.05, localization: 0.05}
seed: 3
obstacles:
  - {name: pillar_a, shape: cylinder, radius: 1.0, length: 8.0, center: [7.0, 7.0, 4.0]}
  - {name: pillar_b, shape: cylinder, radius: 1.0, length: 8.0, center: [13.0, 13.0, 4.0]}
  - {name: beam, shape: box, size: [10.0, 1.0, 1.0], center: [10.0, 10.0, 3.0], rpy: [0.0, 0.0, -0.785398]}
  - {name: crate, shape: box, size: [2.0, 2.0, 2.0], center: [14.0, 6.0, 1.0]}
  - {name: pipe, shape: capsule, radius: 0.5, length: 6.0, center: [6.0, 14.0, 3.0], rpy: [1.570796, 0.0, 0.0]}
  - name: ball
    shape: sphere
    radius: 1.2
    center: [10.0, 4.0, 3.0]
    motion: {type: waypoints, points: [[10.0, 16.0, 5.0], [4.0, 10.0, 3.0]], speed: 1.5}
  - name: drone
    shape: sphere
    radius: 0.8
    center: [16.0, 12.0, 5.0]
    motion: {type: random_acceleration, initial_velocity: [-0.5, 0.3, 0.0], max_acceleration: 0.5, max_speed: 1.0}
