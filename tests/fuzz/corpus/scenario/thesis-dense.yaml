# Thesis Ch. 6 setting: 35 robots (R = 10, r = 1) from around (0, 0) to the goal (150, 250) on the
# built-in thesis-dense map (maps/generators.hpp): a wall across the way with a 5-unit corridor
# that the lattice band cannot pass, so the team goes through in single file.
dim: 2
map: {builtin: thesis-dense, seed: 1}
radius: 10
delta: 1.5
robots: {count: 35, radius: 1.0, start: [0, 0], seed: 1, density: 8}
goal: {position: [150, 250], radius: auto}
heuristic: geodesic
mode: centralized
max_steps: 5000
