# ROS map_server map of the TurtleBot3 simulation world (hexagonal arena with 3 x 3 pillars),
# 0.05 m per cell, in metres. TurtleBot3 Burger-sized robots: body radius 0.105 m, radio and
# sensing range 1 m. Unknown cells (outside the arena) count as obstacles.
dim: 2
map: {file: ../../tests/data/ros/turtlebot3_world.yaml, scale: 1.0, unknown: occupied}
radius: 1.0
delta: 0.15
robots: {count: 8, radius: 0.105, start: [-2.0, 0.0], seed: 1, density: 16, max_speed: 0.1}
goal: {position: [1.8, 0.0], radius: auto}
heuristic: geodesic
max_steps: 2000
