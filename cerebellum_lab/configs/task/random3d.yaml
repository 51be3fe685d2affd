# Random target reaching in 3-D (issue 27): task=random for the spatial arm (robot=ur3_spatial), each reach from
# the previous target, targets the forward kinematics of random pan, shoulder and elbow angles.
#   cerebellum-lab robot=ur3_spatial task=random3d controller=jacobian
defaults:
  - /schema/task/random3d@_here_
  - _self_

name: random3d
n_targets: 10               # as task=random
start: [0.30, 0.19, 0.20]   # m, world; the 3-D star's centre (task=radial3d), near the arm's mid-range pose
min_distance: 0.03          # m; shorter reaches say little about the path shape
# m; the spatial arm's margin workspace is smaller than the plane's (the pan's ±30° gives ±0.1 m of depth), and
# a 20-cm segment rarely stays inside it (measured: most draws rejected)
max_distance: 0.10
target_set: 0               # which random draw: 0 = the experiment's; 1, 2, … fresh held-out sets
speed: 0.005                # m/s, as task=random
tolerance: 0.001            # m, as task=random
timeout_s: 60.0             # s; 3× the nominal time of the longest allowed reach (0.1 m / 5 mm/s = 20 s)
# region: optionally keep the targets within `radius` m of `center` (a world point; null: the whole margin
# workspace)
region:
  center: null
  radius: null
