# The differential map alone, the best map of this package: theta_dot = DM(xdot_ref, theta), no delay
# compensation. The network is configs/network/dm_conjunctive.yaml: the paper's two layers and its
# symmetric STDP, but the input is one gain-field population tuned jointly to the joint angles and the
# direction of x_dot (control/differential_map.py, ConjunctiveCode), so the map can hold the product
# theta_dot = J^-1(theta) x_dot that the paper's separate assemblies add. Babbling covers joint space and
# directions evenly and weights each sample by its novelty (control/babbling.py). The paper's DM is
# controller=dm_paper (the paper experiments' default); the measurements behind the choices are in the
# README ("The differential map: the paper's and a better one").
# Needs a trained map: controller.checkpoint=PATH, or the cached one for this config and seed, or it babbles
# and caches one first (and says which file it used).
defaults:
  - /schema/controller/dm@_here_
  - /network@network: dm_conjunctive   # the network spec: override as controller.network.<key>=...
  - _self_

name: dm                    # the controller (control/dm_controller.py); controller=dm_paper is the paper's variant
checkpoint: null            # path to a DM checkpoint (.npz); null: use/train the cached one
cache_dir: runs/cache/dm    # trained maps, one file per (DM config, babbling, robot, seed) fingerprint
progress: ${progress}       # babbling progress bar
network:
  dimensions: {joints: null}   # laid out for the robot's joints (network.dimensions: null takes its count)
# Where this map is trusted to reach (the paper experiments' random targets): everywhere. Graded over the
# paper's whole joint range (README, "Two DMs"): 50 of 50 random reaches over the whole workspace.
reliable_region: {center: null, radius: null}

coding:
  x_dot_max: 0.15           # unused by the conjunctive code (it codes the direction); kept for the schema
  # The output code spans what the map must command at the reference speed: |J^-1 u| * 0.05 m/s reaches
  # 0.36-0.39 rad/s at the ends of the elbow range (smallest singular value 0.12 m), beyond the paper
  # DM's 0.3.
  theta_dot_max: 0.45
  input_amplitude: 40.0     # as controller/dm_paper.yaml
  output_amplitude: 40.0    # as controller/dm_paper.yaml
  width: 1.0                # the output code's sigma, as controller/dm_paper.yaml
  noise_std: 2.0            # as controller/dm_paper.yaml
  reference_speed: 0.05     # as controller/dm_paper.yaml; babbling samples are presented at this speed too
  input_code:
    kind: conjunctive
    theta_grid: [7, 6]      # joint-space cells: shoulder (80 deg range) x elbow (90 deg)
    directions: 20          # preferred directions of x_dot, 18 deg apart
    theta_width: 0.6        # sigma in grid spacings
    direction_width: 0.6    # sigma in ring spacings
    normalise: max
    min_speed: 0.02         # m/s; slower samples are mostly camera noise and are not presented

babbling:
  strategy: even            # joint space and directions evenly (control/babbling.py)
  iterations: 3000          # the paper's budget
  theta_dot_max: 0.45       # as controller/dm_paper.yaml
  # robot/servo=speedj only (ignored, and out of the map's fingerprint, under the ideal servo): the acceleration
  # the babbling's commands are sent with (speedj takes one with each command). At the servo's own 0.5 rad/s² a
  # babbling command of up to 0.45 rad/s changes the velocity by 0.04 rad/s per period, so the babbled motions are
  # mostly camera noise and the map fails (README, "A servo like the UR3's"). 6 rad/s²: the leading axis reaches
  # the largest babbling command from rest within one 80-ms period (0.45 / 0.08 = 5.6). Check it against your
  # robot's own joint acceleration limit.
  servo_acceleration: 6.0
  checkpoint_every: 500
  grid: 6                   # joint-space cells per joint of the waypoints and of the novelty counts
  teach_velocity: measured  # as controller/dm_paper.yaml
  drift: 0.5                # the pull toward the least-visited cell's waypoint
  novelty_directions: 16    # direction bins per joint cell for the novelty weights
  novelty_cap: 3.0          # novelty weights lie in [1/3, 3]
  # Error-driven revisiting (control/babbling.py): off. Drawing the waypoints' cells by the DM's probed
  # prediction error (largest_error, largest_error_per_visit) made this map worse on held-out seeds
  # (README, "Error-driven revisiting"); null keeps the least-visited cells and probes nothing.
  revisit: null
  probe_every: null
  error_exponent: null
  error_smoothing: null
