# A concave trap: a U opening toward the start lies across the straight line to the goal.
dim: 2
map: {file: trap_world.json}
radius: 10
delta: 1.5
robots: {count: 20, radius: 1.0, start: [0, 0], seed: 1, density: 8}
goal: {position: [0, 100], radius: auto}
heuristic: geodesic
max_steps: 3000
