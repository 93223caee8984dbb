# Issue 18: 35 robots (R = 10, r = 1) on the built-in `maze` map (maps/generators_grid.hpp): a
# perfect maze of 40 x 40 cells with corridors 3 wide (3r: a body passes with r/2 to spare on
# each side) and walls one cell thick, with a 39 x 39 start hall in the lower-left corner and a
# goal hall in the upper-right one (start and goal come from the map: the hall centres
# (19.5, 19.5) and (139.5, 139.5)).
# density 10.5 keeps the placement disc (radius R sqrt(N / density) = 18.3) inside the hall's
# 39 x 39 free square; with --robots 100 set density 30 (`ripsnav bench doors` does so).
dim: 2
map: {builtin: maze, seed: 1, corridor: 3, hall: 40}
radius: 10
delta: 1.5
robots: {count: 35, radius: 1.0, seed: 1, density: 10.5}
goal: {radius: auto}
heuristic: geodesic
mode: centralized
max_steps: 5000
