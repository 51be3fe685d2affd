# @package _global_
# The paper experiments with the better map (controller/dm.yaml: the conjunctive layer, even babbling with
# novelty weighting) in place of the paper's DM, and the random targets over the whole workspace (its
# reliable_region). Does the cerebellum still add when the map is right? (The paper: the DM "does not hold
# much improvement at the correct sensory values".)
#   cerebellum-lab-paper paper_dm=best
defaults:
  - override /controller@controller.dm: dm
