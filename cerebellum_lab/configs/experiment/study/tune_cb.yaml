# @package _global_
# Self-tuning the cerebellum: an Optuna study (the project's sweeper plugin, hydra/sweeper=optuna) over
# the cerebellum's free parameters, the ones the paper does not give, maximising the learning-attributable
# gain on a training task where a predictor matters: radial reaching at 20 mm/s with a camera delay of 8
# periods (the regime of study/lesions and of the delay study's D = 8 row, where the hand-chosen values
# give trained / untrained 0.61 [0.48, 0.73], i.e. a gain of about 0.4).
#   cerebellum-lab -m experiment=study/tune_cb                          # 40 trials, or 6 h, then stop
#   cerebellum-lab -m experiment=study/tune_cb hydra.sweeper.n_trials=20   # the same again: resumes the study
# The sweeper is chosen here (override /hydra/sweeper below; Hydra honours it in a -m run, checked by
# tests/experiments/test_optuna_sweeper.py), so the command need not say hydra/sweeper=optuna.
#
# Each trial is one paper experiment (cerebellum_lab/jobs/paper.py) per TUNING SEED (average_over below):
# the DM alone, the CB learning online for 4 rounds of the 8 targets, then on held-out targets (the star
# rotated by 22.5°) the untrained and the trained-then-frozen CB. The trial's value is the mean over its
# seeds of learning_gain = 1 − trained_cb / untrained_cb of the mean maximum deviation (the app's return
# value, cerebellum_lab/apps/main.py): > 0 when the learning helps. When the study ends, the best parameters are
# written as the preset controller/cb/tuned.yaml in your presets folder, ~/.config/cerebellum-lab (preset
# below; selected with controller/cb=tuned), and a copy into the sweep folder with
# optimization_results.yaml and optuna.log.
#
# The study is stored in runs/optuna/tune_cb.db (SQLite, relative to the directory you start in): the same
# command again adds n_trials more trials to it. A changed search space, task or objective is refused
# (another study_name starts a new study). Cost, measured on 2 cores (2026-12-18): one paper job at D = 8
# takes 85-190 s, a trial (2 seeds, run side by side on joblib's 2 workers) 1 min 51 s to 4 min; 12 trials
# took 28 min 39 s, so 40 trials about 1 h 30 min.
# The first job of each tuning seed also trains that seed's DM once (cached in runs/cache/dm).
#
# The comparison with the hand-chosen values is on seeds never used here: experiment=study/tuned_vs_hand.
defaults:
  - override /task: radial
  - override /controller: dm_cb
  - override /hydra/sweeper: optuna
  - override /hydra/launcher: joblib

job: paper
figures: false
progress: false
log_mcap: false             # the trials' summaries are what the study reads
robot:
  camera:
    delay_periods: ${renamed_from:delay,8}   # 8 unless the old name robot.camera.delay is given
task:
  speed: 0.02
paper:
  experiment: radial
  rounds: 4                 # as study/lesions and the delay study
  snapshots: []
  held_out: {rotation_deg: 22.5}
  probe: {n_states: 50, n_directions: 8, perturbation: 0.3}
  baselines: []

hydra:
  sweeper:
    study_name: tune_cb
    direction: maximize
    objective: learning_gain
    # Tuning seeds. Each trial's value is the mean of learning_gain over these two seeds (one job each):
    # one seed alone is too noisy to rank parameters (the delay study's 95 % interval of the ratio at D = 8
    # is ±0.13 over 5 seeds). The comparison (study/tuned_vs_hand) uses seeds 10-14, never used here, and
    # not those of the hand-chosen studies (0-4) either.
    average_over:
      seed: [100, 101]
    n_trials: 40
    n_jobs: 1               # trials per batch: each is 2 jobs, which joblib's 2 workers run side by side
    max_wall_s: 21600       # 6 h: no new trial starts after it (a running one finishes)
    # The sampler: hydra/sweeper/sampler=tpe (the default) or random. Only the option every sampler has
    # is set here; a sampler's own options keep their node's values (TPE: n_startup_trials 10, the random
    # trials before TPE models the results), so that hydra/sweeper/sampler=random drops them instead of
    # being handed an option it lacks. Change one on the command line
    # (hydra.sweeper.sampler.n_startup_trials=20); one the chosen sampler lacks is refused in one line
    # that lists its options.
    sampler:
      seed: 0
    # The preset of the best values, written when the sweep ends. user:// is the user's presets folder,
    # $XDG_CONFIG_HOME/cerebellum-lab (by default ~/.config/cerebellum-lab): writable, kept across
    # reinstalls (unlike the installed package), the same from any working directory, and in the config
    # search path after the shipped configs, so controller/cb=tuned selects this file. Another place:
    # hydra.sweeper.preset.path=<file>.yaml (e.g. <your --config-dir>/controller/cb/tuned.yaml); null: none.
    preset:
      path: user://controller/cb/tuned.yaml
      package: controller.cb
    params:
      # The hand-chosen value of each is inside its range (configs/controller/dm_cb.yaml and
      # configs/network/cerebellum.yaml give the reasons and the measurements behind them).
      # teaching rate: α_IO_max, the climbing fibres' rate on the taught assembly (hand: 50 Hz)
      controller.cb.coding.io_rate_hz: tag(log, interval(10.0, 200.0))
      # the push-pull reward of the opposite PC assembly, the balance of potentiation and depression (hand: −2)
      controller.cb.coding.opposite_reward: interval(-4.0, -1.0)
      # STDP amplitudes of the parallel fibres: depression S_a, potentiation S_b (hand: 0.025, 0.1)
      controller.cb.network.plasticity.pf_stdp.S_a: tag(log, interval(0.005, 0.1))
      controller.cb.network.plasticity.pf_stdp.S_b: tag(log, interval(0.02, 0.4))
      # STDP windows, ms (hand: 20, 20); the tables stay 20 steps each side (NeMo: P + Q ≤ 64)
      controller.cb.network.plasticity.pf_stdp.tau_a: interval(5.0, 30.0)
      controller.cb.network.plasticity.pf_stdp.tau_b: interval(5.0, 30.0)
      # PC bias, the constant inhibition: below −63.4 a PC rests until driven (hand: −70)
      controller.cb.network.populations.PC.bias: interval(-80.0, -64.0)
      # DCN range: the pacemaker bias sets their resting rate (hand: 20), x_dot_max the decode's full scale in
      # units of v (hand: 2.5). α_DCN_max (dcn_rate_max_hz) is not searched: the decode divides by it and
      # multiplies by x_dot_max, so only their ratio counts.
      controller.cb.network.populations.DCN.bias: interval(10.0, 30.0)
      controller.cb.coding.x_dot_max: interval(1.0, 5.0)
      # MF gain: the receptive-field amplitude of the mossy fibres, NeMo current (hand: 40)
      controller.cb.coding.mf_amplitude: interval(20.0, 60.0)
  launcher:
    n_jobs: 2
