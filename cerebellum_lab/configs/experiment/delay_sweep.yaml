# @package _global_
# How the camera delay degrades the plain map and what the Smith predictor recovers (radial task):
#   cerebellum-lab -m experiment=delay_sweep
defaults:
  - override /task: radial
  - override /hydra/launcher: joblib

figures: false
progress: false

hydra:
  sweeper:
    params:
      controller: jacobian,smith
      robot.camera.delay_periods: 0,1,2,3,5,8
  launcher:
    n_jobs: 2
