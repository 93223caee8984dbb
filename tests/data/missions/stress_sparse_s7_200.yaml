# Found by `ripsnav bench stress`: before the anchoring rule, robot 86 (alone in its motion-clear
# component) walked out of range on a one-robot path at step 487 (CommDisconnected).
dim: 2
map: {builtin: thesis-sparse, seed: 7}
robots: {count: 200, seed: 3}
heuristic: geodesic
max_steps: 600
