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
  ablation_frozen_cb: true   # also run the Smith loop with a CB that never learns (frozen_cb/)
  # The paper does not say how long the CB trained for this task. 4 laps ≈ 2300 iterations, the
  # order of the ~2400 iterations it reports "to train the network to reach in a specific direction".
  training_laps: 4
robot:
  camera:
    delay: 2                # as in paper/random_reach (the paper gives no D)
