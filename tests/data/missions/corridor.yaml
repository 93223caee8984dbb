# A lattice band cannot pass a corridor 5 wide (2.5 robot diameters) and 30 long: the team must go
# through in single file on degenerate frontiers, then re-form.
dim: 2
map: {file: corridor_world.json}
radius: 10
delta: 1.5
robots: {count: 20, radius: 1.0, start: [50, 20], seed: 1, density: 8}
goal: {position: [50, 160], radius: auto}
heuristic: geodesic
max_steps: 3000
