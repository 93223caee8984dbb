dim: 2
map: {builtin: maze, seed: 3, scale: 0.5, corridor: 4, hall: 12}
robots: {count: 10, seed: 2}
mode: decentralized
