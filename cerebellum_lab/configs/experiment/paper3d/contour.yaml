# @package _global_
# The paper's contour following in 3-D (issue 27): experiment=paper/contour for the spatial arm, on the ∞ of a
# plane tilted 30° toward the camera's depth (task=contour3d), seen by the stereo rig; the same conditions and
# summary keys, plus task_dim: 3.
#   cerebellum-lab experiment=paper3d/contour
defaults:
  - override /robot: ur3_spatial
  - override /task: contour3d
  - override /controller: dm_cb3d

job: paper
paper:
  experiment: contour
  held_out: {mirror: true}  # the same ∞ traversed the other way round, as paper/contour
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  baselines: []
  training_laps: 4          # as paper/contour
robot:
  camera:
    delay_periods: ${renamed_from:delay,2}   # as paper/contour
