# MovingAI den520d (Dragon Age: Origins, 256 x 257 cells) at 1 unit per cell: corridors are
# 10-30 units wide, a good fit for the thesis' R = 10 and r = 1. The team starts in the large
# lower-left hall and meets in the diamond-shaped room on the lower right.
dim: 2
map: {file: ../../tests/data/movingai/den520d.map, resolution: 1.0, origin: [0, 0]}
radius: 10
delta: 1.5
robots: {count: 35, radius: 1.0, start: [59.5, 102.5], seed: 1, density: 8}
goal: {position: [209.5, 69.5], radius: auto}
heuristic: geodesic
max_steps: 5000
