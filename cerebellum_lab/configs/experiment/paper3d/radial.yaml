# @package _global_
# The paper's radial reaching in 3-D (issue 27): experiment=paper/radial for the spatial arm, on the 3-D star
# (task=radial3d: ±x, ±y, ±z and the eight diagonals, 5 cm), seen by the stereo rig. The same four conditions
# (without_cb, with_cb, untrained_cb, trained_cb, and without_cb_held_out) and summary keys as the planar
# experiment, plus task_dim: 3.
#   cerebellum-lab experiment=paper3d/radial
defaults:
  - override /robot: ur3_spatial
  - override /task: radial3d
  - override /controller: dm_cb3d

job: paper
paper:
  experiment: radial
  # held-out targets: the star turned 22.5° about the vertical, halfway between the trained azimuths of its x, y
  # and diagonal directions (±z are on the axis of the turn and stay where they are: 2 of its 14 targets)
  held_out: {rotation_deg: 22.5}
  # the forward-model probe, as paper/radial's: 200 held-out states over the star's ball × 8 directions on the
  # sphere, the DM's command perturbed by 30 %
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  baselines: []
  rounds: 8                 # as paper/radial: every target 8 times, in rounds
  snapshots: [4, 8]
robot:
  camera:
    delay_periods: ${renamed_from:delay,2}   # as paper/radial (the paper gives no D)
