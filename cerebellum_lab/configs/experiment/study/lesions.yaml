# @package _global_
# The paper's future work, "to test the effect of cerebellar disfunctions in the control tasks": every
# lesion of configs/lesion/ over seeds, in the regime where the intact cerebellum's learning helps
# (radial reaching at 20 mm/s with a camera delay of 8 periods: trained / untrained 0.61 [0.48, 0.73] in
# the delay study). Each job is one paper experiment with that lesion (the DM-alone phase has no
# cerebellum, so it is the same in every job of a seed). When the sweep ends the aggregate callback
# writes aggregate.json and aggregate_lesion.png into the sweep folder.
#   cerebellum-lab -m experiment=study/lesions
#   cerebellum-lab -m experiment=study/lesions seed=0,1,2,3,4     # more seeds
# lesion=gc_fraction removes half the granule cells (configs/lesion/gc_fraction.yaml); for another
# fraction sweep lesion.fraction with lesion=gc_fraction in a second sweep.
defaults:
  - override /task: radial
  - override /controller: dm_cb
  - override /hydra/launcher: joblib

job: paper
figures: false
progress: false
log_mcap: false
robot:
  camera:
    delay_periods: ${renamed_from:delay,8}
task:
  speed: 0.02
paper:
  experiment: radial
  rounds: 4                 # as the delay study
  snapshots: []
  held_out: {rotation_deg: 22.5}
  probe: {n_states: 50, n_directions: 8, perturbation: 0.3}
  baselines: []

hydra:
  sweep:
    subdir: ${hydra.job.num}_${task.name}_lesion_${lesion.kind}_seed${seed}   # the folder names its lesion
  sweeper:
    params:
      lesion: none,io,pf_plasticity,pc,dcn,gc_fraction
      seed: 0,1,2
  launcher:
    n_jobs: 2
  callbacks:
    aggregate:
      _target_: cerebellum_lab.analysis.aggregate.AggregateCallback
      figure_x: lesion
