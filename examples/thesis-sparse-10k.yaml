# The whole 10,000-robot mission of README "Performance": thesis-sparse at scale 10, from the
# start [0, 0] to the goal [1500, 2500]; it ends `reached` after 5,423 certified steps (36,708
# with planner.pushes: 1). Run it with --trajectory-every 1000 (every step of trajectory.csv
# would be about 20 GB). Those figures were measured with the goal ball, so the file keeps
# region: ball; the geodesic default (README, Final status) would change when the team counts
# as gathered.
dim: 2
map: {builtin: thesis-sparse, seed: 1, scale: 10}
robots: {count: 10000, seed: 1}
goal: {region: ball}
heuristic: geodesic
max_steps: 100000
