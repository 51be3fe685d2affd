# Radial reaching in 3-D (issue 27): targets `radius` from the centre along ±x, ±y, ±z and the eight diagonals,
# each reached from the centre, for the spatial arm (robot=ur3_spatial).
#   cerebellum-lab robot=ur3_spatial task=radial3d controller=jacobian
defaults:
  - /schema/task/radial3d@_here_
  - _self_

name: radial3d
center: [0.30, 0.19, 0.20]  # m, world; in front of the rig, near the spatial arm's mid-range pose (0.33, 0.19,
                            # 0.21), where the star and any overshoot stay clear of the joint stops
radius: 0.05                # m; the pan's ±30° leaves about ±0.1 m of depth at this reach: half the plane's 10 cm
diagonals: true             # the eight (±1, ±1, ±1)/√3 besides ±x, ±y, ±z: 14 targets
rotation_deg: 0.0           # the star turned about the vertical z (counter-clockwise from above); ±z stay where they are
repetitions: 1              # each target once; the cerebellum's experiments repeat them
order: by_target
return_mode: reposition     # as task=radial: each reach from the centre, independent
speed: 0.005                # m/s, as task=radial
tolerance: 0.001            # m, as task=radial
timeout_s: 60.0             # s, as task=radial
