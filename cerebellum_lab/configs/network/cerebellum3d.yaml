# The paper's cellular cerebellum for a 3-D task space (issue 27): configs/network/cerebellum.yaml row for row, every
# population, projection and plasticity table as there, with one more task axis (each number is written here, as
# every shipped network's is: tests/network/test_spec.py). The planar file stays as it is (its assembly names, order
# and random draws are the planar runs', bit for bit). What grows with the task dimension m (3; the joints n come
# from the robot, theta_{joints}):
#   - MF: one ẋ_ref assembly per world axis (x, y, z): 2n + m assemblies of `assembly_size`;
#   - PC, IO, DCN: a push-pull pair (positive, negative change) per axis: 2m assemblies each;
#   - PC → DCN: crossed per axis, as in the plane (a PC taught by the positive IO inhibits the negative DCN).
# The GC layer does not grow (1000, the table's N): each GC takes one MF of each assembly (controller.cb.network.
# projections.MF_GC, RandPerAssembly n 1 in controller/dm_cb.yaml), 2n + m = 9 inputs on the spatial arm against
# 6 in the plane. Its cost against the planar network: `python benchmarks/dimension_cost.py`.
#   cerebellum-lab robot=ur3_spatial robot/camera=stereo task=radial3d controller=dm_cb3d
# The rest of this header and every comment below are the planar file's.
#
# The paper's cellular cerebellum, Table "CB Network Parameters", row for row (Zahra, Navarro-Alarcon
# & Tolu, "Vision-Based Control for Robots by a Fully Spiking Neural System Relying on Cerebellar
# Predictive Learning"). Every number printed in the table appears here as printed; each reading the
# table leaves open is written beside it. Weights are in NeMo's units (current per spike, Q11.20 fixed
# point, |w| < 2048): the paper built the network with NeMo.
#
# Connector names are the paper's (Rand, Prob, A2A, O2O) plus GroupO2O for the group-wise one-to-one
# the text describes; PyNN names (FixedNumberPre, FixedProbability, AllToAll, OneToOne,
# AssemblyToAssembly) are accepted too. Override anything from the command line, e.g.
#   cerebellum-lab-network network.projections.MF_GC.connector.n=6 network.populations.PC.bias=-80
defaults:
  - /schema/network@_here_
  - _self_

name: cerebellum3d

# What the network is laid out for: an assembly name holding {joints} is one assembly per joint
# (theta_{joints} is theta_1, theta_2 for 2 joints). 2 is the paper's planar UR3, for the network on its
# own (cerebellum-lab-network, the benchmarks); a controller lays it out for its robot's joints (its file
# sets null here, and the robot's count fills it), so robot=planar3 gets theta_1 … theta_3.
dimensions:
  joints: 2

populations:
  # MF: a 0.1, b 0.2, c -65, d 2, N 20.
  # N is read as neurons PER ASSEMBLY: the text gives every encoded dimension its own assembly of MF
  # ("each dimension of either the joint space or task space is encoded by an assembly"), and 20 is a
  # population-code size, not a whole layer for 6 variables. The assemblies (J_MF = 6) are the
  # forward model's inputs: MF_JS = joint angles θ and the DM's command θ̇_cmd (the "motor commands"),
  # MF_TS = the desired task-space velocity ẋ_ref (the text: "based on the current robot states and the
  # desired spatial velocity"). The MF group split (JS/TS) is kept in the names.
  MF:
    neuron: {a: 0.1, b: 0.2, c: -65.0, d: 2.0}
    assembly_size: 20
    assemblies: ["JS_theta_{joints}", "JS_theta_dot_{joints}", TS_x_dot_ref_1, TS_x_dot_ref_2, TS_x_dot_ref_3]
    v0: -65.0
    bias: 0.0   # no constant current: the MF fire only under their receptive-field currents
  # GC: a 0.02, b 0.25, c -65, d 2, N 1000 — one population of 1000 (the granular layer has no
  # assemblies; N here is the whole population).
  GC:
    neuron: {a: 0.02, b: 0.25, c: -65.0, d: 2.0}
    assembly_size: 1000
    v0: -65.0
    bias: 0.0   # no constant current: the GC fire only on their MF input
  # PC: a 1, b 1.5, c -60, d 0, N 8. PC, IO and DCN have n_TS = 2 groups (x, y) × 2 assemblies
  # (positive, negative change). N is read, as for MF, as neurons PER ASSEMBLY: the column gives MF
  # "20" per encoded dimension, and the decode equation speaks of "n_DCN the number of DCN neurons in
  # each assembly". So 8 PC per assembly, 32 in all. (The other reading, N as the whole population —
  # 2 PC, 2 IO, 1 DCN per assembly — leaves one DCN neuron per assembly, whose spike count over an
  # 80-ms iteration quantises ẋ_cereb to α_DCN_max/12.5 Hz steps; set assembly_size 2, 2, 1 for it.)
  # The constant inhibition ("an inhibiting signal is introduced all the time to the PC") is not in
  # the table. With a = 1, b = 1.5 a PC has a resting point only for a constant input below about
  # −63.4 (0.04v² + 3.5v + 140 + I = 0 needs 12.25 ≥ 0.16·(140 + I)); above that it fires at hundreds
  # of Hz whatever its synapses do. −70 puts the PC just below that edge: it rests until its climbing
  # fibre (IO → PC, 500) drives it, and parallel-fibre input of a few units can then make it fire —
  # the bistability the text asks for.
  PC:
    neuron: {a: 1.0, b: 1.5, c: -60.0, d: 0.0}
    assembly_size: 8
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]
    v0: -65.0
    bias: -70.0
  # IO: a 0.1, b 0.2, c -65, d 2, N 8 — 8 per assembly, as PC. IO activity is set by the teaching
  # rule (α_IO_max on the assembly chosen by the sign of e_pred): it is imposed from outside.
  IO:
    neuron: {a: 0.1, b: 0.2, c: -65.0, d: 2.0}
    assembly_size: 8
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]
    v0: -65.0
    bias: 0.0   # no constant current: the teaching rule forces the IO spikes
  # DCN: a 0.05, b 0.1, c -65, d 2, N 4 — 4 per assembly (n_DCN = 4 in the decode equation).
  # With b = 0.1 an Izhikevich neuron needs a constant input above ≈ 10 to fire ((5 − b)² ≥ 0.16·(140
  # + I)), more than the all-to-all MF input (weight 1.0, a few MF spikes per ms) provides. Real DCN
  # neurons are intrinsic pacemakers that fire tonically without input, so the DCN get a constant
  # bias (not in the table) so that PC inhibition can lower and IO excitation raise the rate that
  # ẋ_cereb is decoded from. 20: a trained cerebellum's PC fire at 100–200 Hz, and with a bias of 10
  # they pushed the DCN down to ~35 Hz, where 4 neurons × 80 ms give ~12 spikes per assembly and the
  # decode lost a third of what the PC knew (corr(PC+ − PC−, ẋ_true) 0.875, corr(DCN+ − DCN−, ẋ_true)
  # 0.71); at 20 the DCN keep ~140 Hz and the decode keeps more (0.77). Measured with the offline
  # teaching of `python benchmarks/cerebellum_probe.py --stages` (before settle_steps was added).
  DCN:
    neuron: {a: 0.05, b: 0.1, c: -65.0, d: 2.0}
    assembly_size: 4
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]
    v0: -65.0
    bias: 20.0

projections:
  # MF → GC: Rand, P 4, ε_init 1.6. As printed: 4 random MF neurons per GC from the whole MF layer.
  # The text says instead "one random MF neuron from each assembly" — with J_MF = 6 that is 6 inputs,
  # so the two disagree. The table is kept here; the text's reading is
  #   network.projections.MF_GC.connector={type: RandPerAssembly, n: 1}
  MF_GC:
    pre: MF
    post: GC
    connector: {type: Rand, n: 4}
    weight: 1.6
    weight_profile: constant   # every synapse gets `weight` (assembly_distance scales it, as the DM's lateral)
    delay: 1
  # MF → DCN: A2A, P 1.0, ε_init 1.0. P = 1.0 for an all-to-all is redundant; read as all pairs.
  MF_DCN:
    pre: MF
    post: DCN
    connector: {type: A2A}
    weight: 1.0
    weight_profile: constant
    delay: 1
  # GC → PC: Prob, P 0.8, ε_init 0.2, ε_max 8.0 — the parallel fibres, the only plastic synapses.
  GC_PC:
    pre: GC
    post: PC
    connector: {type: Prob, p: 0.8}
    weight: 0.2
    weight_profile: constant
    delay: 1
    plasticity: pf_stdp
  # IO → PC: O2O, ε_init 500 — the climbing fibres, "analogous to around 300 synapses" in one.
  # IO and PC both have 4 assemblies of 8 neurons in the same order, so O2O (neuron i → neuron i) is
  # the group-wise pairing of the text. NeMo saturates an input sum at the int32 range (≈ ±2048), so two
  # coincident CF spikes into one PC cannot exceed that.
  IO_PC:
    pre: IO
    post: PC
    connector: {type: O2O}
    weight: 500.0
    weight_profile: constant
    delay: 1
  # IO → DCN: O2O, ε_init 1.7. IO has 8 neurons per assembly and DCN 4, so a literal O2O is
  # impossible; read as the group-wise one-to-one of the text (every IO neuron of an assembly → every
  # DCN neuron of the same assembly).
  IO_DCN:
    pre: IO
    post: DCN
    connector: {type: GroupO2O}
    weight: 1.7
    weight_profile: constant
    delay: 1
  # PC → DCN: O2O, ε_init −5.0 — the same group-wise reading (8 → 4 per assembly), with the sign crossed: a PC
  # taught by the POSITIVE IO (e_pred > 0: the prediction was too low) must raise ẋ_cereb when it later
  # fires on its own, so it inhibits the NEGATIVE DCN of its DOF (and vice versa). The paper says only
  # that "the connections between PC and DCN follow the same concept to enable the activation of the
  # right group"; with name-matched wiring learning would increase |e_pred| (tests/control prove the
  # crossed sign reduces it). For the uncrossed reading: network.projections.PC_DCN.connector.assembly_map=null
  PC_DCN:
    pre: PC
    post: DCN
    connector:
      type: GroupO2O
      assembly_map: {x_pos: x_neg, x_neg: x_pos, y_pos: y_neg, y_neg: y_pos, z_pos: z_neg, z_neg: z_pos}
    weight: -5.0
    weight_profile: constant
    delay: 1

plasticity:
  # The antisymmetric rule of the paper (Δt = t_post − t_pre):
  #   Δε = −S_a·exp(−|Δt|/τ_a) for Δt ≤ 0,  S_b·exp(−Δt/τ_b) for Δt > 0.
  # The printed exponent exp(−Δt/τ_a) with Δt ≤ 0 grows without bound; it is read as decaying in
  # |Δt|. The paper gives no S_a, S_b, τ_a, τ_b. τ = 20 ms is the classic window of pair-based STDP
  # (Song, Miller & Abbott 2000). S_b = 0.2 > S_a = 0.05: under NeMo's nearest-neighbour pairing a GC
  # firing at a steady rate around an IO-evoked PC spike has arrivals on both sides, so with S_a = S_b
  # the two branches cancel and nothing is learnt (measured: the prediction stayed at 0 while the
  # motion was 5 mm/s); a potentiation four times the depression makes the PF weights of the GC active
  # in a taught state grow by ~0.1 per climbing-fibre spike, i.e. from 0.2 to a PC-driving few units
  # within one reach (~250 iterations), "reaching a certain value after several iterations".
  # Halved (S_a 0.025, S_b 0.1) together with the lower bound and the push-pull balance below: the
  # steady-state jitter of a sign-driven learner grows with its step, and with the full step the
  # trained weights hovered around values 0.2 apart.
  # Windows of 20 steps cover one τ each side (NeMo allows P + Q ≤ 64).
  # ε_max 8.0: NeMo's four-argument setStdpFunction(pre, post, minW, maxW) means excitatory weights
  # in [0, maxW], so PF weights live in [w_min_exc, 8].
  # w_min_exc 0.01, not NeMo's 0: under NeMo's rule a weight of exactly 0 stays 0, and with a floor of 0
  # the depressing rewards killed the parallel fibres for good (53 % of GC → PC synapses dead after
  # 2000 teaching iterations, 86 % with the stronger push-pull below; the paper trains > 10 000). At
  # 0.01 a silenced fibre adds 1/20 of its initial weight per spike and can be potentiated again. The
  # bound alone let the weights drift up and saturate (mean 4.8 of 8: every PC firing at ~190 Hz in
  # every state); the balance that holds them is the push-pull reward of the opposite PC assembly,
  # controller.cb.coding.opposite_reward = −2 (configs/controller/dm_cb.yaml).
  pf_stdp:
    rule: antisymmetric
    S_a: 0.025
    S_b: 0.1
    tau_a: 20.0
    tau_b: 20.0
    pre_window: 20
    post_window: 20
    w_min_exc: 0.01
    w_max_exc: 8.0
    w_min_inh: 0.0
    w_max_inh: -8.0
