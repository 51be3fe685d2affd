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
  ablation_frozen_cb: true   # also run the Smith loop with a CB that never learns (frozen_cb/)
  rounds: 8                 # "repeat the reaching motion eight times for each of the 8 targets"
  snapshots: [4, 8]         # the paper's panels (b) and (c); (a) is the DM alone
robot:
  camera:
    delay: 2                # as in paper/random_reach (the paper gives no D)
