# A closed mesh obstacle from a file: the unit cube of Cube.off (OFF format) in the middle of an
# explicit 10 x 10 x 10 world; the straight line from start to goal runs through the cube.
# Lengths are in the mesh's units: radio range 1, body radius 0.1.
dim: 3
map: {file: ../../tests/data/mesh3d/Cube.off, bounds: {min: [-5, -5, -5], max: [5, 5, 5]}}
radius: 1.0
delta: 0.15
robots: {count: 20, radius: 0.1, start: [-3, -3, -3], seed: 1, density: 12, max_speed: 0.1}
goal: {position: [3, 3, 3], radius: auto}
heuristic: euclidean
max_steps: 3000
