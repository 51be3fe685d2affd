# @package _global_
# The paper's contour following (section "Contour Following", Fig. 7): the ∞ contour, R = 7 cm, 80
# points, each within 1 mm or skipped after 1 s; the DM alone, then DM + CB after training laps.
#   cerebellum-lab experiment=paper/contour
defaults:
  - override /task: contour
  - override /controller: dm_cb

job: paper
paper:
  experiment: contour
  # untrained_cb and trained_cb are tested on held-out targets the cerebellum never trained on:
  # the ∞ traversed the other way round: every segment in the opposite direction.
  held_out: {mirror: true}
  # The forward-model probe (cerebellum_lab/jobs/forward_probe.py): 200 held-out states over the
  # task's disc × 8 reference directions; the DM's command for each is perturbed by 30 % of its size
  # (Gaussian, per joint) so that the command is not a function of ẋ_ref alone and the probe can tell
  # a forward model of the arm from "what follows when this reference is asked for".
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  # Classical controllers to run on the held-out targets too (jacobian: the ideal inverse Jacobian, no
  # predictor; smith: the Smith predictor on the true model, the upper bound). The delay study sets both.
  baselines: []
  # The paper does not say how long the CB trained for this task. 4 laps ≈ 2300 iterations, the
  # order of the ~2400 iterations it reports "to train the network to reach in a specific direction".
  training_laps: 4
robot:
  camera:
    delay_periods: ${renamed_from:delay,2}   # as in paper/random_reach (the paper gives no D)
