# OctoMap's example scan geb079.bt (a corridor of building 079, University of Freiburg; 0.08 m
# voxels, 39 x 15 x 3 m). Lengths in metres: body radius 0.1 m (a small drone), radio and sensing
# range 1 m. Unobserved voxels inside the scan's box count as obstacles, so the team flies through
# the observed free space of the corridor, from its west end to the hall near its east end.
dim: 3
map: {file: ../../tests/data/octomap/geb079.bt, unknown: occupied}
radius: 1.0
delta: 0.15
robots: {count: 8, radius: 0.1, start: [-5, 0, 1], seed: 1, density: 16, max_speed: 0.1}
goal: {position: [23, 0, 1], radius: auto}
heuristic: geodesic
max_steps: 3000
