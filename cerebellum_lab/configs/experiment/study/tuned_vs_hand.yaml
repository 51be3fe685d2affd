# @package _global_
# The tuned cerebellum (controller/cb=tuned, written by experiment=study/tune_cb) against the hand-chosen
# one (controller/cb=hand) on seeds never used in tuning (the study tunes on seeds 100 and 101) nor in the
# studies the hand-chosen values were measured with (0-4): the same task as study/tune_cb, radial reaching
# at 20 mm/s with a camera delay of 8 periods, each job one paper experiment. When the sweep ends the
# aggregate callback writes aggregate.json (per preset: n, mean, sd and 95 % t-interval of every metric,
# learning_effect.mean_max_deviation_ratio and the paired trained − untrained difference included) and
# aggregate_controller_cb.png into the sweep folder.
#   cerebellum-lab -m experiment=study/tuned_vs_hand hydra.sweep.dir=runs/tuned_vs_hand   # 10 paper runs
#   cerebellum-lab-aggregate runs/tuned_vs_hand --x controller/cb
# Until the study has written controller/cb/tuned.yaml into your presets folder (~/.config/cerebellum-lab,
# or $XDG_CONFIG_HOME/cerebellum-lab; study/tune_cb's hydra.sweeper.preset), controller/cb=tuned is refused.
# Keep the task below as study/tune_cb's (tests/experiments/test_optuna_sweeper.py checks they agree).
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
    delay_periods: ${renamed_from:delay,8}   # 8 unless the old name robot.camera.delay is given
task:
  speed: 0.02
paper:
  experiment: radial
  rounds: 4
  snapshots: []
  held_out: {rotation_deg: 22.5}
  probe: {n_states: 50, n_directions: 8, perturbation: 0.3}
  baselines: []

hydra:
  sweeper:
    params:
      controller/cb: hand,tuned
      seed: 10,11,12,13,14
  launcher:
    n_jobs: 2
  callbacks:
    aggregate:
      _target_: cerebellum_lab.analysis.aggregate.AggregateCallback
      figure_x: controller/cb
