# @package _global_
# The classical baselines on every task with and without camera delay:
#   cerebellum-lab -m experiment=classical_table
defaults:
  - override /hydra/launcher: joblib

figures: false              # 18 runs; plot the ones you want afterwards
progress: false

hydra:
  sweeper:
    params:
      task: radial,random,contour
      controller: jacobian,smith,coarse
      robot.camera.delay_periods: 0,3
  launcher:
    n_jobs: 2               # the lab machine has 2 cores
