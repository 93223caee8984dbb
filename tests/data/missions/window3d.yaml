# 3D: 20 robots through the built-in 3d-window slab (one 6 x 6 opening, 3 robot diameters wide).
dim: 3
map: {builtin: 3d-window, seed: 1}
radius: 10
delta: 1.5
robots: {count: 20, radius: 1.0, start: [0, 0, 0], seed: 1, density: 8}
goal: {position: [60, 60, 60], radius: auto}
heuristic: geodesic
max_steps: 3000
