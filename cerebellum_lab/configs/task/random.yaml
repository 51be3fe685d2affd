# Random target reaching (paper Fig. 4): random reachable targets, each reach starting from the previous target.
defaults:
  - /schema/task/random@_here_
  - _self_

name: random
n_targets: 10               # reaches per run (the paper trains ~10000 iterations; use more for learning runs)
start: [0.315, 0.175]       # m; first reach starts at the radial centre, the middle of the workspace
min_distance: 0.05          # m; shorter reaches say little about the path shape
max_distance: 0.20          # m; keeps a reach below 40 s at 5 mm/s, comparable to the radial reaches
target_set: 0               # which random draw of targets: 0 = the experiment's; 1, 2, … fresh held-out sets
speed: 0.005                # m/s, the same as the radial task so the two compare
tolerance: 0.001            # m, as the radial task
timeout_s: 120.0            # s; 3x the nominal time of the longest allowed reach (0.2 m / 5 mm/s = 40 s)
# Targets are FK images of joint angles drawn uniformly inside the range shrunk by robot.workspace_margin_deg,
# redrawn until the whole straight path from the previous target stays inside that margin workspace.
# region: optionally keep the targets within `radius` m of `center` (null: the whole margin workspace).
region:
  center: null
  radius: null
