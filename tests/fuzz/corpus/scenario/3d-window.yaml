# 3D: 50 robots (R = 10, r = 1) from around (0, 0, 0) to (60, 60, 60) through a slab with one
# 6 x 6 opening (3 robot diameters) that a tetrahedral lattice cannot pass in formation.
dim: 3
map: {builtin: 3d-window, seed: 1}
radius: 10
delta: 1.5
robots: {count: 50, radius: 1.0, start: [0, 0, 0], seed: 1, density: 8}
goal: {position: [60, 60, 60], radius: auto}
heuristic: geodesic
mode: centralized
max_steps: 5000
