# Contour following (paper Fig. 7): the infinity contour x = cx + 0.5 R sin(2g), y = cy + R cos(g) as 80
# sequential targets, starting and ending at g = 0.
defaults:
  - /schema/task/contour@_here_
  - _self_

name: contour
center: [0.315, 0.175]      # m; same centre as the radial star: the contour (7 cm x 3.5 cm) is far from the stops
radius: 0.07                # m; the paper's R_t = 7 cm
n_points: 80                # the paper's 80 points (5.3 mm apart along the 0.427 m contour)
speed: 0.010                # m/s; the paper takes ~46 s without CB for 80 points = 0.58 s per 5.3 mm segment,
                            # i.e. ~9-10 mm/s; slower speeds would hit the 1 s skip limit on every point
mirror: false               # true: x ↦ 2cx − x, the same ∞ traversed the other way round (held-out motions)
tolerance: 0.001            # m; the paper: "with a defined accuracy (less than 1mm)"
timeout_s: 1.0              # s; the paper: "within a time limit (1s), otherwise the target is skipped"
filter_time_constant: 0.4   # s; the paper filters the contour error with a first-order filter of unstated
                            # constant; 0.4 s (5 periods) removes per-period chatter but keeps the ~0.5 s
                            # point-to-point structure
