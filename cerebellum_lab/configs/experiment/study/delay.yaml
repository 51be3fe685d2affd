# @package _global_
# Where prediction matters: the camera delay D × the reference speed, on radial reaching and the ∞
# contour, over seeds. Every job is one paper experiment (cerebellum_lab/jobs/paper.py) at its
# (task, D, speed, seed): the DM alone, the CB learning online, and, on held-out targets, the untrained
# and the trained-then-frozen CB and the two classical baselines (the ideal Jacobian without a
# predictor, and the Smith predictor on the true model: the upper bound). When the sweep ends the
# aggregate callback writes aggregate.json (mean, sd, 95 % t-interval per group, paired trained −
# untrained) and aggregate_robot_camera_delay_periods.png (deviation / contour error vs D, one line per
# condition) into the sweep folder.
#   cerebellum-lab -m experiment=study/delay
#   cerebellum-lab -m experiment=study/delay task.speed=0.02 robot.camera.delay_periods=0,2,4,8   # a smaller grid
# (a sweep value given on the command line replaces the one below). Jobs run two at a time on joblib;
# hydra.launcher.n_jobs sets how many.
defaults:
  - override /task: radial
  - override /controller: dm_cb
  - override /hydra/launcher: joblib

job: paper
figures: false
progress: false
log_mcap: false             # 108 jobs: the summaries are what the study reads
paper:
  experiment: ${task.name}  # radial or contour: the paper experiment of the swept task
  rounds: 4                 # radial: 4 rounds of the 8 targets with the learning CB (the paper's snapshot b)
  snapshots: []
  training_laps: 4          # contour: as paper/contour
  held_out: ${paper.held_out_by_task.${task.name}}
  held_out_by_task:         # as the paper experiments: the rotated star, the ∞ the other way round
    radial: {rotation_deg: 22.5}
    contour: {mirror: true}
  probe: {n_states: 50, n_directions: 8, perturbation: 0.3}   # 400 questions: the probe per job stays cheap
  baselines: [jacobian, smith]

hydra:
  sweeper:
    params:
      task: radial,contour
      robot.camera.delay_periods: 0,1,2,4,6,8
      task.speed: 0.005,0.01,0.02
      seed: 0,1,2
  launcher:
    n_jobs: 2
  callbacks:
    aggregate:
      _target_: cerebellum_lab.analysis.aggregate.AggregateCallback
      figure_x: robot.camera.delay_periods
