# Issue 18: 35 robots (R = 10, r = 1) on the built-in `rooms` map (maps/generators_grid.hpp): a
# 4 x 4 grid of 39 x 39 rooms with walls one cell thick and one door 3 cells wide (3r: a body
# passes with r/2 to spare on each side) in every wall, in the style of the MovingAI room maps.
# The team starts in the lower-left room and meets in the upper-right one (start and goal come
# from the map: the room centres (19.5, 19.5) and (139.5, 139.5)).
# density 10.5 keeps the placement disc (radius R sqrt(N / density) = 18.3) inside the room's
# 39 x 39 free square; with --robots 100 set density 30 (`ripsnav bench doors` does so).
dim: 2
map: {builtin: rooms, seed: 1, door: 3, room: 40}
radius: 10
delta: 1.5
robots: {count: 35, radius: 1.0, seed: 1, density: 10.5}
goal: {radius: auto}
heuristic: geodesic
mode: centralized
max_steps: 5000
