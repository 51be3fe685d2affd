# Radial reaching (paper Fig. 6): 8 targets 10 cm from a central start, 45 deg apart, each reached from the
# centre, repeated R times.
defaults:
  - /schema/task/radial@_here_
  - _self_

name: radial
center: [0.315, 0.175]      # m; the point with the largest joint-limited inscribed circle (13.5 cm with the 5 deg
                            # margin), so the 10 cm star and any overshoot stay clear of the joint stops
radius: 0.10                # m; the paper's 10 cm
n_targets: 8                # 45 deg apart, target 0 along +x, counter-clockwise
repetitions: 8              # the paper repeats each reach 8 times (learning curve of the cerebellum)
order: by_target            # by_target: the R repeats of a target in a row ("2400 iterations ... to reach in a
                            # specific direction" = 8 x 300); by_round: the 8 targets, then again
rotation_deg: 0.0           # deg; the star turned counter-clockwise (22.5: the held-out star halfway between
                            # the trained directions, used to test a trained cerebellum on reaches it never made)
return_mode: reposition     # reposition: the arm is moved back to the centre between reaches (each target "tested
                            # independently"); servo: the controller drives it back (an unmeasured reach)
speed: 0.005                # m/s of the target generator; 10 cm in 20 s = 250 iterations, close to the paper's
                            # ~300 iterations per reach (which include the DM's detours)
tolerance: 0.001            # m; a reach ends when the camera sees the marker within 1 mm (the paper's contour
                            # accuracy; no value is given for reaching)
timeout_s: 60.0             # s; 3x the nominal 20 s reach, then the reach counts as failed
