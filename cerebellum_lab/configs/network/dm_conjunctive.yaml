# The conjunctive differential map (controller=dm): the paper's two layers, its all-to-all plastic
# excitatory and inhibitory synapses, its symmetric STDP and its output layer with distance-graded
# lateral inhibition (configs/network/differential_map.yaml), but ONE input population whose neurons are
# each tuned to a joint configuration and a direction of x_dot together: a gain field (controller.coding.
# input_code, control/differential_map.py). An input neuron is active only where both its posture and its
# direction are present, so what it teaches the output belongs to one (theta, direction) pair and the map
# can hold theta_dot = J^-1(theta) x_dot, a product, where the paper's separate assemblies can only add a
# function of x_dot to one of theta.
defaults:
  - /schema/network@_here_
  - _self_

name: dm_conjunctive

# What the network is laid out for: an assembly name holding {joints} is one assembly per joint
# (theta_{joints} is theta_1, theta_2 for 2 joints). 2 is the paper's planar UR3, for the network on its
# own (cerebellum-lab-network, the benchmarks); a controller lays it out for its robot's joints (its file
# sets null here, and the robot's count fills it), so robot=planar3 gets theta_1 … theta_3.
dimensions:
  joints: 2

populations:
  # 7 x 6 joint cells x 20 directions = 840 neurons (controller.coding.input_code.theta_grid, .directions:
  # the sizes must agree, the DM refuses others). Measured on seeds 0-4 (3000 even, novelty-weighted
  # babbling iterations, graded over the whole joint range): 6 x 6 x 16 (576) 11.9 deg mean direction
  # error, 90th percentile 24.5; 7 x 6 x 16 (672) 12.0 / 23.4; 7 x 6 x 20 (840) 10.6 / 20.3. A finer code
  # has fewer babbling samples per neuron (3000 / 840 ~ 3.6 at its centre) and learns later (the map is
  # worse than the paper's until ~1000 iterations); the 840 still fits the 10-s babbling budget.
  input:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}   # regular spiking, as the paper's DM
    assembly_size: 840
    assemblies: [theta_x_dot]
    v0: -65.0
    bias: 0.0   # as the paper's DM: the layers fire under their receptive-field currents (and noise)
  output:
    neuron: {a: 0.02, b: 0.2, c: -65.0, d: 8.0}
    assembly_size: 50         # as the paper's DM (40: 10.9 / 20.8 deg, no faster on 2 cores)
    assemblies: ["theta_dot_{joints}"]
    v0: -65.0
    bias: 0.0

projections:
  # Input -> output, the paper's exc/inh pair, scaled by 4 with the rule's S and bounds: a sample drives
  # only ~3-4 input neurons at full strength (against ~10 across the paper's four assemblies), so an
  # output neuron needs ~4x the weight per input spike to reach the firing the population code reads.
  # With the paper's 0.5 / S 0.02 / bounds 10 (on an 8 x 6 x 24 prototype), 81 % of the answers were silent
  # after 3000 iterations.
  input_output_exc:
    pre: input
    post: output
    connector: {type: A2A}
    weight: 2.0
    weight_profile: constant
    delay: 1
    plasticity: dm_stdp
  input_output_inh:
    pre: input
    post: output
    connector: {type: A2A}
    weight: -2.0
    weight_profile: constant
    delay: 1
    plasticity: dm_stdp
  # As the paper's DM: one bump per output assembly.
  output_lateral:
    pre: output
    post: output
    connector: {type: GroupO2O, allow_self: false}
    weight: -12.0
    weight_profile: assembly_distance
    delay: 1

plasticity:
  # The paper's rule and windows (configs/network/differential_map.yaml), S and bounds x 4 (see above).
  # S 0.16 learns sooner (13.5 deg mean at 1500 iterations against 21, seeds 0-1) and ends worse (11.0 deg,
  # 90th percentile 23.7 at 3000, against 10.5 / 20.6): the last samples weigh too much.
  dm_stdp:
    rule: symmetric
    S: 0.08
    tau_1: 10.0
    tau_2: 10.0
    pre_window: 25
    post_window: 25
    w_min_exc: 0.0
    w_max_exc: 40.0
    w_min_inh: 0.0
    w_max_inh: -40.0
