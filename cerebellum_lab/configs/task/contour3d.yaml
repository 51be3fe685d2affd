# The ∞ contour off the plane (issue 27): the paper's ∞ (task=contour) on a plane of the world tilted about x
# toward the camera's depth, for the spatial arm (robot=ur3_spatial). "In the future, non-planar motions need to be
# studied" (the paper's last lines).
#   cerebellum-lab robot=ur3_spatial task=contour3d controller=jacobian
defaults:
  - /schema/task/contour3d@_here_
  - _self_

name: contour3d
center: [0.30, 0.19, 0.20]  # m, world; the 3-D star's centre (task=radial3d)
# m; the plane's 7 cm would take the tilted ∞'s ends (±R along the tilted vertical) toward the shoulder's and the
# elbow's stops at this centre; 5 cm, the 3-D star's radius, stays inside the margin workspace
radius: 0.05
# degrees; the vertical x–z plane turned 30° toward the depth y: the curve leaves the plane by up to R·sin 30° =
# 25 mm, where the stereo rig's depth error is largest
tilt_deg: 30.0
n_points: 80                # as task=contour (the paper's 80 points), here 3.8 mm apart along the shorter curve
speed: 0.010                # m/s, as task=contour
mirror: false               # true: the same ∞ traversed the other way round (the held-out motions)
tolerance: 0.001            # m, as task=contour (the paper: "less than 1mm")
timeout_s: 1.0              # s, as task=contour ("within a time limit (1s), otherwise the target is skipped")
filter_time_constant: 0.4   # s, as task=contour
