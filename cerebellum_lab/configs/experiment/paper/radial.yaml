# @package _global_
# The paper's radial reaching (section "Radial Reaching", Fig. 6): 8 targets 10 cm from the centre,
# 45° apart; the DM alone, then DM + CB reaching every target 8 times (in rounds), with snapshots
# after 0, 4 and 8 repetitions.
#   cerebellum-lab experiment=paper/radial
defaults:
  - override /task: radial
  - override /controller: dm_cb

job: paper
paper:
  experiment: radial
  # untrained_cb and trained_cb are tested on held-out targets the cerebellum never trained on:
  # the star rotated by 22.5°, halfway between the trained directions.
  held_out: {rotation_deg: 22.5}
  # The forward-model probe (cerebellum_lab/jobs/forward_probe.py): 200 held-out states over the
  # task's disc × 8 reference directions; the DM's command for each is perturbed by 30 % of its size
  # (Gaussian, per joint) so that the command is not a function of ẋ_ref alone and the probe can tell
  # a forward model of the arm from "what follows when this reference is asked for".
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  # Classical controllers to run on the held-out targets too (jacobian: the ideal inverse Jacobian, no
  # predictor; smith: the Smith predictor on the true model, the upper bound). The delay study sets both.
  baselines: []
  rounds: 8                 # "repeat the reaching motion eight times for each of the 8 targets"
  snapshots: [4, 8]         # the paper's panels (b) and (c); (a) is the DM alone
robot:
  camera:
    delay_periods: ${renamed_from:delay,2}   # as in paper/random_reach (the paper gives no D)
