# The paper's differential map alone (its "DM only"): theta_dot = DM(xdot_ref, theta), no delay compensation.
# The paper's network (configs/network/differential_map.yaml: two layers, all to all, x_dot and theta in
# separate input assemblies) trained by the paper's random motor babbling. The paper experiments use it
# (controller/dm_cb.yaml embeds it), so their "without CB" is the paper's DM. controller=dm is the better map.
# Its network, coding and babbling nodes are those controller=dm had before the conjunctive map, so the
# cached maps of that time (runs/cache/dm/dm_<fingerprint>.npz) are found and used as they are.
# Needs a trained map: controller.checkpoint=PATH, or the cached one for this config and seed, or it babbles
# and caches one first (and says which file it used).
defaults:
  - /schema/controller/dm@_here_
  - /network@network: differential_map   # the network spec: override as controller.network.<key>=...
  - _self_

name: dm                    # the controller (control/dm_controller.py); this file is its paper variant
checkpoint: null            # path to a DM checkpoint (.npz); null: use/train the cached one
cache_dir: runs/cache/dm    # trained maps, one file per (DM config, babbling, robot, seed) fingerprint
progress: ${progress}       # babbling progress bar
network:
  dimensions: {joints: null}   # laid out for the robot's joints (network.dimensions: null takes its count)
# Where this map is trusted to reach: the paper experiments' random targets are drawn here. Within 15 cm
# of the centre shared with the radial star and the contour. Above y ≈ 0.38 m (shoulder raised beyond
# −90°) the Jacobian turns with the shoulder angle, which a two-layer map whose θ inputs add to its output
# cannot follow: the trained map's direction error there is 70–90° (cerebellum-lab-grade-dm heat map), and
# there neither the DM nor the CB's correction (which needs the map within 90° of the truth) reach the
# targets. The paper notes such weak regions of its DM. Not part of the map's fingerprint (it changes no weight).
reliable_region:
  center: [0.315, 0.2]
  radius: 0.15

coding:
  # Babbling moves the marker at up to ~0.1 m/s (theta_dot_max 0.3 rad/s through a Jacobian of norm
  # 0.2-0.45 m); 0.15 m/s covers it with room, so the ẋ code does not saturate.
  x_dot_max: 0.15
  # The output code spans the babbling commands.
  theta_dot_max: 0.3
  # 40 (NeMo units) drives a regular-spiking neuron at its receptive-field centre to ~75-110 Hz, i.e.
  # 6-9 spikes per 80-ms iteration; with 10 only 1-2 spikes came, too few for STDP or decoding.
  input_amplitude: 40.0
  output_amplitude: 40.0
  width: 1.0                # σ = one spacing of preferred values: ~3 neurons strongly active per value
  # Weak background noise in both layers (Bouganis & Shanahan): it jitters spike times so co-driven
  # neurons do not lock phase, and gives weakly driven inputs occasional spikes, so the map starts to
  # form earlier; the strong lateral inhibition keeps those spikes out of the read-out (σ ≥ 3 leaks
  # them in and shrinks the decoded magnitude).
  noise_std: 2.0
  # The map is linear in |ẋ|: ẋ_ref (5-10 mm/s in the tasks) is presented scaled to a typical babbling
  # speed and the decoded θ̇ scaled back, so the map serves any task speed.
  reference_speed: 0.05

babbling:
  strategy: random          # the paper's independent random commands; `coverage` evens out joint space
  iterations: 3000          # the paper: "around 3000 iterations ... 240 s in simulation time"
  # "Random babbling commands of a few degrees" (Bouganis & Shanahan): 0.45 rad/s for 80 ms = 2°.
  # Wider than the ±0.3 rad/s the output codes: the joints' lag makes the reached velocity ~0.6-0.7
  # of the command, and bumps taught at the ends of the range offset the read-out's pull to the centre
  # (3000 random iterations: 0.3 → 42°, magnitude ratio 0.37; 0.45 → 39°, 0.66).
  theta_dot_max: 0.45
  # robot/servo=speedj only (ignored, and out of the map's fingerprint, under the ideal servo): the acceleration
  # the babbling's commands are sent with (speedj takes one with each command). At the servo's own 0.5 rad/s² a
  # babbling command of up to 0.45 rad/s changes the velocity by 0.04 rad/s per period, so the babbled motions are
  # mostly camera noise and the map fails (README, "A servo like the UR3's"). 6 rad/s²: the leading axis reaches
  # the largest babbling command from rest within one 80-ms period (0.45 / 0.08 = 5.6). Check it against your
  # robot's own joint acceleration limit.
  servo_acceleration: 6.0
  checkpoint_every: 500     # iterations between resumable checkpoints
  grid: 6                   # coverage schedule: joint-space cells per joint (waypoints go to the least-visited of 6x6)
  # The output layer is taught the joint velocity the encoders measured over the period (Δθ/Δt), not the
  # command: the joints lag the command, and the camera's ẋ is J·Δθ/Δt. Pairing ẋ with the command put
  # the taught pairs 30-50° apart (the coverage schedule's turns made it worse). `commanded` for the other.
  teach_velocity: measured
