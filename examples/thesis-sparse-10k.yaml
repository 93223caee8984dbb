# The whole 10,000-robot mission of README "Performance": thesis-sparse at scale 10, from the
# start [0, 0] to the goal [1500, 2500]; it ends `reached` after 36,708 certified steps.
# Run it with --trajectory-every 1000 (every step of trajectory.csv would be about 20 GB).
dim: 2
map: {builtin: thesis-sparse, seed: 1, scale: 10}
robots: {count: 10000, seed: 1}
heuristic: geodesic
max_steps: 100000
