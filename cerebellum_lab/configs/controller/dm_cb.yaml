# The paper's full system: the differential map (DM) with the cellular cerebellum (CB) as a Smith
# predictor. The DM part is controller/dm_paper.yaml (as controller.dm.*), the cerebellum's network is
# configs/network/cerebellum.yaml (as controller.cb.network.*). See cerebellum_lab/control/cb_controller.py
# for the loop, step by step.
defaults:
  - /schema/controller/dm_cb@_here_
  - /controller@dm: dm_paper   # the paper's DM; controller@controller.dm=dm puts the better map in
  - /network@cb.network: cerebellum
  - _self_
  # A preset of the cerebellum's free parameters (configs/controller/cb/, merged at controller.cb after
  # this file): hand, the values below and in network/cerebellum.yaml; tuned, the Optuna study's best
  # (experiment=study/tune_cb writes it into ~/.config/cerebellum-lab/controller/cb/). Select with
  # controller/cb=tuned.
  - cb: hand

name: dm_cb

smith:
  # How the difference ẋ_ref − ẋ_pred corrects the DM's input. The paper: "the difference between ẋ_ref
  # and ẋ_pred shall provide the necessary correction". `proportional`: ẋ_in = ẋ_ref + K(ẋ_ref − ẋ_pred)
  # removes only part of a map error (a rotation φ becomes ≈ φ/2 at K = 1) and at K·|map gain| ≈ 1 it
  # oscillates; `integral`: ẋ_in += K(ẋ_ref − ẋ_pred) each period drives the predicted motion onto the
  # reference, and is stable for K < 2cos φ. `none` leaves the DM's input uncorrected (the CB still
  # learns, and with position_prediction the target generator still sees the predicted position).
  correction: integral
  # K = 0.25: with an untrained CB the feedback is the camera's velocity D + 1 periods late, and an
  # integrator around a 4-period delay is stable only for K ≲ 0.35; once the CB predicts, the delay
  # the loop sees shrinks to one period (the Smith predictor's point).
  gain: 0.25
  # The Smith predictor's position: the target generator sees x̂ = x_s + Δt·Σ(ẋ_cereb + e_pred) over the
  # D commands the delayed camera has not yet seen. false: the delayed reading, as the paper's block
  # diagram draws it (only the velocity is corrected).
  position_prediction: true
  # replay: teach the CB with the state it predicted from, τ = D + 1 periods ago; current: with the
  # present state (one network run per period fewer, mismatched by τ).
  teach_with: replay
  learning: true            # the CB learns online from e_pred
  # Anti-windup: |ẋ_in| ≤ 3·|ẋ_ref|. Where the DM is off by more than ~90° no correction of its input
  # converges and the integral would wind up into an orbit around the target (measured); the bound
  # keeps the command finite there.
  max_input_ratio: 3.0
  # First-order filter (time constant in periods) on e_pred where it enters ẋ_pred and x̂ (teaching
  # uses the raw e_pred). The camera velocity is noisy (0.2 px on a 0.69 mm pixel → ≈ 2.5 mm/s per
  # reading at 80 ms, half the reaching speed); unfiltered, that noise is fed straight into the DM's
  # input. 0 = no filter (the paper's equation as written).
  e_pred_filter_periods: 0.0
  # true: ẋ_pred = ẋ_cereb + e_pred (the paper's equation). false: ẋ_pred = ẋ_cereb, the cerebellum's
  # forward model alone drives the correction (an ablation: then the learning is what makes it work).
  use_e_pred: true
  # Which command the forward model's prediction ẋ_pred is for. `issued`: the one being issued now —
  # a provisional command from the uncorrected input, the cerebellum's prediction for it, then the
  # corrected command (one more DM and CB run per period). A Smith predictor's model must act before
  # the camera sees the motion, from the first period of every reach: this is the paper's "these
  # predictions are provided ahead … allows for the modulation of the reference value sent to the DM
  # before attempting the motion". `previous`: the prediction made one period earlier for the previous
  # command (the first wave's reading; at D = 0 it made learning change nothing at all).
  predict: issued

cb:
  network:
    dimensions: {joints: null}   # laid out for the robot's joints (the network's dimensions: null takes its count)
    projections:
      # The table prints MF → GC "Rand, P 4" (4 random MF per GC); the text says "each neuron in the GC
      # is connected to one random neuron from each assembly of neurons in the MF layer". With J_MF = 6
      # the two differ, and the text's reading is used here: with 4 random MF most GC never see the
      # command θ̇, and the prediction for a reach generalised with the wrong sign to the opposite reach
      # (measured). configs/network/cerebellum.yaml keeps the table's value; delete this to use it.
      MF_GC:
        connector: {type: RandPerAssembly, n: 1}
  # The cerebellum's developmental phase (control/cerebellum_babbling.py), before any task, as the DM's
  # babbling: random states over the DM's reliable region (controller.dm.reliable_region), references in
  # random directions, the DM's command perturbed by `perturbation`, taught with the arm's motion J(θ)·θ̇.
  # 0 iterations: the paper's cerebellum, which learns only in the task. The paper experiments' untrained_cb
  # is the cerebellum before babbling and task (never learnt); babbled_cb, after babbling, before the task.
  babbling:
    iterations: 0
    perturbation: 0.3       # as the forward-model probe's: the command is not a function of ẋ_ref alone
  # The cerebellum codes velocities in units of the task speed v (ẋ/v, θ̇/v): the forward model
  # ẋ = J̃(θ)θ̇ is linear in v, so one trained CB serves every speed. Ranges below are in those units.
  coding:
    # What the mossy fibres carry, in the order of the MF assemblies (network.populations.MF.assemblies).
    inputs: [theta, theta_dot, x_dot_ref]
    # Teaching iterations count exactly the pairings of their own 80 ms (the engine's closed STDP
    # window). NeMo's rule evaluates a PC spike 20 ms after it, so the last quarter of each teaching
    # window would be lost and the next prediction run's last 20 ms credited to the next reward.
    closed_window: true
    # The network time of one prediction or teaching window, in 1-ms steps. null: the control period (80 ms),
    # the paper's "an iteration means introducing the inputs for 80ms and the output is decoded based on neural
    # activity during that period". The network is simulated, not run in real time (the paper: 240 s of
    # simulation in 30 s), so its window may be longer than the camera's period: a PC firing ~50 Hz gives
    # ~4 spikes in 80 ms, too few for its count to follow its drive (r² 0.68, measured), and spike counts
    # grow with the window. Costs the network time in proportion.
    window_ms: null
    # Steps (ms) each prediction and each teaching window first runs on its new input, IO silent and no
    # learning: the network comes from another state (the previous command, or a teaching window with
    # the IO firing), and the GC/PC need ~20 ms to answer the new one. Without it that transient is
    # decoded, and paired with the teaching signal. Measured: probe R² 0.565/0.644 → 0.589/0.689,
    # r2_identity 0.44/0.45 → 0.57/0.61 (benchmarks/cerebellum_probe.py, 3000 iterations); costs
    # 20/80 more network time. 0: the first wave's back-to-back windows.
    settle_steps: 20
    # |θ̇|/v = |J⁻¹ ẋ_ref|/v ≤ 1/σ_min(J) ≈ 1/0.15 m over the workspace, plus the DM's excess: 8 rad/m.
    theta_dot_max: 8.0
    x_dot_ref_max: 1.0      # ẋ_ref/v is a unit vector: its components lie in [−1, 1]
    # ẋ_max_j of the DCN decode, in units of v. The DCN swing about ±50 Hz around their rest rate, i.e.
    # ±(50·n_DCN)/(α_max·n_DCN) = ±0.5 of the full scale: 2.5 lets the prediction reach ±1.25 v.
    x_dot_max: 2.5
    # 40 (NeMo units) makes the MF at the centre of its field fire at ~110 Hz and GC respond sparsely
    # (~14 % active per state, ~2 Hz mean); with 20, GC stayed almost silent and PF learning stalled.
    mf_amplitude: 40.0
    mf_width: 1.0
    # α_IO_max, not in the paper. 50 Hz: each teaching iteration delivers ~4 climbing-fibre spikes per
    # IO neuron (10 Hz gave < 1, too few PF pairings per iteration for learning within the paper's
    # ~2400 iterations per direction).
    io_rate_hz: 50.0
    # α_DCN_max of the decode equation: the DCN's rate range with the MF drive and pacemaker bias
    # (≈ 50 Hz at rest with the pacemaker bias of 10, up to ~100 Hz when excited).
    dcn_rate_max_hz: 100.0
    # push_pull: the PC assembly whose IO fired gets reward +1 and the opposite assembly of its DOF −1
    # (plasticity gated per PC by its climbing fibre; see control/cerebellum.py); gate: opposite 0;
    # global: NeMo's reward 1 for every synapse (measured: both PC assemblies drift to their bound);
    # climbing_fibre: the PF change is paired with the climbing-fibre spikes onto its PC, not with the PC's own
    # spikes, with a non-associative change per PF spike of the opposite sign (the Marr–Albus–Ito form,
    # network/taught_plasticity.py): its fixed point is a zero median error, and the common mode of a PC
    # pair never drifts. Measured against push_pull below and in README "What the cerebellum adds".
    teaching: push_pull
    # climbing_fibre only: the weight change per (PF spike, CF spike) pair in a teaching window. 0.04: a GC
    # firing its typical 1–2 spikes in a window with c_max = 4 CF spikes moves its synapse by ~0.1, the step
    # of the paper's rule at S_b = 0.1 (measured at 0.01: the same R² after twice the iterations).
    cf_gain: 0.04
    # climbing_fibre only: the non-associative change per PF spike as a share of the balanced one
    # (cf_gain · c_max / 2, c_max = α_IO_max · 80 ms): 1 keeps the pair's common mode fixed under the sign rule.
    pf_balance: 1.0
    # The reward of the opposite PC assembly under push_pull. A climbing-fibre spike makes its PC fire,
    # so the taught assembly always potentiates (its CF-evoked spikes follow the active parallel fibres),
    # while the opposite assembly depresses only through the spikes its parallel fibres drive. With −1
    # the two cannot balance when errors of both signs are equally likely: both assemblies' weights
    # climb until every PC fires at ~190 Hz in every state (measured: mean PF weight 4.8 of 8 with
    # w_min_exc 0.01) and the DCN that decode ẋ_cereb are pushed to the bottom of their range. With −2
    # the pair settles where potentiation and depression balance: with c ≈ 4 CF-evoked spikes per
    # teaching iteration, f PF-driven ones and errors of either sign equally likely, p·(c + f) =
    # κ·(1 − p)·f gives f = c/(κ − 1) = 4 spikes per iteration (50 Hz) instead of no balance at κ = 1;
    # measured: mean PF weight 1.3, no fibre saturated or dead. Held-out probe after 4000 offline
    # teaching iterations (benchmarks/cerebellum_probe.py): R² 0.50/0.68 (x/y) against 0.48/0.50 with −1 and
    # the floor of 0 (53 % dead).
    opposite_reward: -2.0
    io_dead_zone: 0.0       # |e_pred|/v below which the IO stays silent; 0 = the paper's sign rule
    # 0: the paper's IO rule, α_IO_max for an error of either size (its sign picks the assembly). > 0: a
    # graded olive, α_IO_max·min(1, |e_pred|/v / io_full_scale), which makes the learning an LMS
    # (a step in proportion to the error) rather than a sign-LMS; an alternative the paper does not take.
    io_full_scale: 0.0
    # Measured (benchmarks/cerebellum_probe.py, 3000 iterations): probe R² 0.53/0.65 at 0.5 against
    # 0.56/0.64 with the sign rule: no gain, so the paper's rule stays.
    # A tonic olive (climbing_fibre teaching only, io_full_scale > 0): both IO assemblies of a DOF fire at
    # α_IO_max/2 and the error moves them apart, α± = α_IO_max/2·(1 ± clip(e/io_full_scale, −1, 1)), as the real
    # olive's ~1–10 Hz firing is modulated up and down by the error. With the climbing-fibre rule's balanced
    # non-associative term (c_max/2 per PF spike) each PC pair's change is then ∝ the error: least mean squares,
    # not sign-LMS, and the common mode still cannot drift. false: the paper's one-sided IO.
    io_tonic: false
    # What a teaching window pairs the error with. replay: the network runs again on the state that made the
    # prediction, τ = D + 1 periods ago (smith.teach_with). trace: the prediction window's own granule-cell
    # counts, kept as an eligibility trace until the camera sees the motion (the teaching delay; Herreros &
    # Verschure's eligibility matched to it): no network run to teach, and the pairing is with exactly the
    # activity that made the prediction. Needs teaching climbing_fibre, whose change reads counts.
    eligibility: replay
    # The task's teaching error is scaled by this before it reaches the olive; babbling's is not. With the
    # tonic olive (whose change is ∝ the error) it is the task's learning rate relative to babbling's: the
    # babbled forward model is refined in the loop rather than overwritten by the loop's ẋ ≈ ẋ_ref. 1: the
    # same rate (the paper has no babbling); below 1 needs io_tonic.
    online_rate: 1.0
    dcn_noise_std: 2.0      # current noise of the DCN, decorrelating the neurons of an assembly
    # Current noise of the PC (sd, NeMo units, every step; its own random stream). The table's PC (a 1, b 1.5)
    # is all-or-none: silent below an input of ≈ −64, 167 Hz just above. The PCs of an assembly share most of
    # their parallel fibres and all of their teaching, so without noise they switch together and the
    # assembly's count is a staircase of its drive; independent noise dithers the onset. 0: the paper's PC.
    pc_noise_std: 0.0
