# @package _global_
# The paper's random target reaching in 3-D (issue 27): experiment=paper/random_reach for the spatial arm
# (task=random3d), seen by the stereo rig; the same conditions and summary keys, plus task_dim: 3.
#   cerebellum-lab experiment=paper3d/random_reach
defaults:
  - override /robot: ur3_spatial
  - override /task: random3d
  - override /controller: dm_cb3d

job: paper
paper:
  experiment: random_reach
  held_out: {target_set: 1}  # a fresh draw of random targets, as paper/random_reach
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  baselines: []
  # as paper/random_reach: the reaches repeated (learning) until this many iterations have run
  training_iterations: 10000
  # the targets lie where the DM is trusted (task.region := controller.dm.reliable_region: a ball for the
  # paper's map, the whole workspace for one trusted everywhere)
  targets_in_dm_region: true
robot:
  camera:
    delay_periods: ${renamed_from:delay,2}   # as paper/random_reach
task:
  n_targets: 10
  region: {center: null, radius: null}       # null here: paper.targets_in_dm_region sets it
