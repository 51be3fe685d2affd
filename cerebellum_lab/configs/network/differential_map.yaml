# The differential map (DM) of the paper's section "The Differential Mapping Spiking Neural Network":
# an input layer of n + m assemblies (task-space velocity ẋ_1..n, joint angles θ_1..m) and an output
# layer of m joint-velocity assemblies (θ̇_1..m), all-to-all plastic excitatory AND inhibitory synapses
# from input to output, and inhibition inside each output assembly that grows with the distance
# between the neurons' preferred values. n = m = 2 for the planar UR3.
#
# The paper gives no number for the DM (it cites Zahra et al. 2020/2021, which descend from Bouganis
# & Shanahan, IJCNN 2010). Every value below is a modeller's choice; the reason is beside it, and all
# can be overridden (controller.network.<key>=… from the command line).
defaults:
  - /schema/network@_here_
  - _self_

name: differential_map

# What the network is laid out for: an assembly name holding {joints} is one assembly per joint
# (theta_{joints} is theta_1, theta_2 for 2 joints). 2 is the paper's planar UR3, for the network on its
# own (cerebellum-lab-network, the benchmarks); a controller lays it out for its robot's joints (its file
# sets null here, and the robot's count fills it), so robot=planar3 gets theta_1 … theta_3.
dimensions:
  joints: 2

populations:
  # 50 neurons per assembly: enough for a population code whose decoding error (spacing / √active
  # neurons) is a few per cent of the range, small enough that 3000 babbling iterations take seconds
  # (Bouganis & Shanahan used assemblies of this order). Regular-spiking cortical neurons (Izhikevich's
  # RS: a 0.02, b 0.2, c −65, d 8) for both layers: the DM models motor cortex.
  input:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}
    assembly_size: 50
    assemblies: [x_dot_1, x_dot_2, "theta_{joints}"]
    v0: -65.0
    bias: 0.0   # no constant current: both layers fire under their receptive-field currents (and noise)
  output:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}
    assembly_size: 50
    assemblies: ["theta_dot_{joints}"]
    v0: -65.0
    bias: 0.0

projections:
  # Input → output, excitatory half of the all-to-all pair. Starts at 0.5, cancelled by the −0.5 of
  # the inhibitory half, so that before training the input does not drive the output (an untrained map
  # commands nothing) and STDP alone decides which pairs excite (up to w_max_exc).
  input_output_exc:
    pre: input
    post: output
    connector: {type: A2A}
    weight: 0.5
    weight_profile: constant
    delay: 1
    plasticity: dm_stdp
  # Input → output, inhibitory half: the same pairs with −0.5. NeMo adds the same signed STDP change
  # to inhibitory weights, so correlated pairs lose their inhibition while uncorrelated pairs (their
  # depression from background noise) gain it: after babbling an input neuron excites the output
  # values seen with it and inhibits the others.
  input_output_inh:
    pre: input
    post: output
    connector: {type: A2A}
    weight: -0.5
    weight_profile: constant
    delay: 1
    plasticity: dm_stdp
  # Lateral inhibition inside each output assembly, growing linearly with the distance |i − j| between
  # preferred values up to −12 at the far end (≈ −0.25 per neighbour step): neighbours barely compete,
  # distant values strongly, so an assembly settles on one bump — one commanded value — instead of a
  # smear. It matters because the input → output weights carry a pedestal: the θ assemblies are
  # independent of θ̇ during babbling and the rule only potentiates co-active pairs, so every output
  # neuron receives much the same drive from them; without strong competition the population vector
  # is pulled to the centre of the range (measured on a 4×4 grid × 8 directions after 3000 random
  # iterations: −1 → 51° mean direction error, magnitude ratio 0.55; −12 → 39°, ratio ≈ 1).
  output_lateral:
    pre: output
    post: output
    connector: {type: GroupO2O, allow_self: false}
    weight: -12.0
    weight_profile: assembly_distance
    delay: 1

plasticity:
  # The symmetric rule, read as a Mexican hat: S·(1 − (Δt/τ1)²)·exp(−|Δt|/τ2) (the printed
  # exp(+|Δt|/τ2) grows without bound). NeMo pairs each postsynaptic spike with the NEAREST arrival in
  # the potentiating and in the depressing group, so the potentiating half-width τ1 must exceed half
  # the inter-spike interval of co-driven neurons: regular-spiking neurons under the 40-unit receptive
  # field current adapt to ~75 Hz (ISI ≈ 13 ms), hence τ1 = 10 ms (with τ1 = 6 ms co-active pairs were
  # measured to depress on balance). τ2 = 10 ms and windows of 25 steps each side (P + Q = 50 ≤ 64)
  # keep the depressing flank (10 < |Δt| ≤ 25 ms) for near-misses and the background noise.
  # S = 0.02 and the bounds ±10: an output neuron must receive a net current of ~10 units from the
  # ~1.2 input spikes per ms of a coded sample to fire at a useful rate, so weights need a range of
  # about 10; with S = 0.02 the map forms within ~1000 of the paper's 3000 babbling iterations
  # (measured: mean direction error 31° after 2000 iterations; S = 0.1 saturated weights and overfitted
  # the last samples, 49°).
  dm_stdp:
    rule: symmetric
    S: 0.02
    tau_1: 10.0
    tau_2: 10.0
    pre_window: 25
    post_window: 25
    w_min_exc: 0.0
    w_max_exc: 10.0
    w_min_inh: 0.0
    w_max_inh: -10.0
