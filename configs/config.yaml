# cerebellum-lab: one closed-loop experiment = robot + task + controller (+ optional experiment preset).
# Run from the repository root:  cerebellum-lab task=radial controller=jacobian robot.camera.delay=3 seed=1
# Sweeps:                        cerebellum-lab -m seed=0,1 hydra/launcher=joblib
defaults:
  - _self_
  - robot: ur3
  - task: radial
  - controller: jacobian
  - experiment: null        # e.g. experiment=classical_table (files in configs/experiment/, `# @package _global_`)

job: servo                  # servo: run the task with the controller; dm_babbling: train + grade a DM;
                            # paper: one of the paper's experiments with and without the cerebellum
paper: null                 # the paper experiment's settings (configs/experiment/paper/*.yaml)
seed: 0                     # every random draw comes from (seed, object name) -> same config + seed = same numbers
figures: true               # render the paper-style plot of the task into the run folder (analysis.figures.plot_run)
progress: true              # tqdm bar over control iterations on stderr; false for batch jobs / CI
log_mcap: true              # write log.mcap (simulated-time log of states, targets, commands, internals)

hydra:
  run:
    # %f (microseconds) keeps two runs started in the same second apart; the runner also refuses to
    # overwrite a folder that already holds a summary.json or log.mcap.
    dir: runs/${task.name}/${controller.name}/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra.job.num}_${task.name}_${controller.name}_seed${seed}
  job:
    chdir: false            # relative paths stay relative to where the command was started (the repo root)
