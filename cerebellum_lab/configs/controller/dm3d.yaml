# The better differential map (controller=dm) for the spatial arm (robot=ur3_spatial, issue 27): the same two
# layers, symmetric STDP and gain-field input, with a joint-space grid over the pan, shoulder and elbow and the
# directions of ẋ on a sphere instead of a ring (control/differential_map.py, preferred_directions).
#   cerebellum-lab robot=ur3_spatial task=radial3d controller=dm3d
# Every value not below, and its reason, is controller/dm.yaml's.
defaults:
  - dm
  - _self_

network:
  populations:
    input:
      assembly_size: 4800   # = 5 × 6 × 5 joint cells × 32 directions (coding.input_code; checked before a run)
coding:
  input_code:
    # joint cells: pan (60° range) 15° apart, shoulder (80°) 16°, elbow (90°) 22.5°: the plane's 13–18° on the
    # shoulder and elbow (its grid 7 × 6), one joint more
    theta_grid: [5, 6, 5]
    # 32 points of a Fibonacci sphere, √(4π/32) = 36° apart: with direction_width 0.6 (σ 22°) a direction is
    # shared by ~3 neighbours, as the plane's 20 directions 18° apart with σ 11° are by ~2 on the ring
    directions: 32
babbling:
  # The plane's budget, 3000. The sphere's 150 × 32 (cell, direction) pairs are 5.7 times the plane's 42 × 20, so
  # 17 000 iterations would present each as often; measured on seed 0 (radial3d at D = 0, the DM alone): 1000
  # iterations reach 14 of 14 targets (9.2 mm, 28.5 s per reach), 17 000 also 14 of 14 (9.8 mm, 27.3 s), so the
  # extra babbling buys nothing and costs 10 minutes. Each neighbour of a (cell, direction) pair teaches it too
  # (theta_width, direction_width 0.6 of a spacing).
  iterations: 3000
  checkpoint_every: 1000
  # the novelty weights bin the plane's direction angle; in 3-D they are off (refused there, job_checks)
  novelty_directions: null
  novelty_cap: null
