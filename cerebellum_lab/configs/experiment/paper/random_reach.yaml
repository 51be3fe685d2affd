# @package _global_
# The paper's random target reaching (section "Random Target Reaching"): the DM alone, then DM + CB
# after ca. 10 000 training iterations on the same motions.
#   cerebellum-lab experiment=paper/random_reach
defaults:
  - override /task: random
  - override /controller: dm_cb

job: paper
paper:
  experiment: random_reach
  # untrained_cb and trained_cb are tested on held-out targets the cerebellum never trained on:
  # a fresh draw of random targets (the experiment trains on set 0).
  held_out: {target_set: 1}
  # The forward-model probe (cerebellum_lab/jobs/forward_probe.py): 200 held-out states over the
  # task's disc × 8 reference directions; the DM's command for each is perturbed by 30 % of its size
  # (Gaussian, per joint) so that the command is not a function of ẋ_ref alone and the probe can tell
  # a forward model of the arm from "what follows when this reference is asked for".
  probe: {n_states: 200, n_directions: 8, perturbation: 0.3}
  # Classical controllers to run on the held-out targets too (jacobian: the ideal inverse Jacobian, no
  # predictor; smith: the Smith predictor on the true model, the upper bound). The delay study sets both.
  baselines: []
  # "After ca. 10000 training iterations, the same motions are repeated with the active cerebellum":
  # the reaches of the task are repeated (learning) until at least this many iterations have run.
  training_iterations: 10000
  # The random targets lie where the DM is trusted to reach (task.region := controller.dm.reliable_region):
  # for the paper's DM within 15 cm of the centre shared with the radial star and the contour
  # (configs/controller/dm_paper.yaml says why); for the better map (paper_dm=best) the whole reachable
  # workspace. false: task.region as given.
  targets_in_dm_region: true
robot:
  camera:
    # The paper does not give its dead time D ("the delay in sensor readings and the time needed for the
    # robot to take action"). 2 periods = 160 ms: a 30-fps camera with marker tracking and the robot's
    # command latency. Sweep it: robot.camera.delay_periods=0,1,2,3,5
    delay_periods: ${renamed_from:delay,2}   # 2 unless the old name robot.camera.delay is given (config/renamed_keys.py)
task:
  n_targets: 10             # the paper's figure shows a handful of random reaches; 10 give a mean ± sd
  # null here: paper.targets_in_dm_region sets it to controller.dm.reliable_region
  region: {center: null, radius: null}
