# The paper's cellular cerebellum for a 3-D task space (issue 27): configs/network/cerebellum.yaml, every
# population, projection and plasticity table as there, with one more task axis. The planar file stays as
# it is (its assembly names, order and random draws are the planar runs', bit for bit).
#
# What grows with the task dimension m (here 3; the joints n come from the robot, theta_{joints}):
#   - MF: one ẋ_ref assembly per world axis (x, y, z): 2n + m assemblies of `assembly_size`;
#   - PC, IO, DCN: a push-pull pair (positive, negative change) per axis: 2m assemblies each;
#   - PC → DCN: crossed per axis, as in the plane (a PC taught by the positive IO inhibits the negative DCN).
# The GC layer does not grow (1000, the table's N): each GC takes one MF of each assembly
# (controller.cb.network.projections.MF_GC, RandPerAssembly n 1 in controller/dm_cb.yaml), so it sees
# 2n + m = 9 inputs on the spatial arm against 6 in the plane. Its cost against the planar network:
# `python benchmarks/dimension_cost.py` (README, "A servo like the UR3's, a stereo rig, and the arm in 3-D").
#   cerebellum-lab robot=ur3_spatial robot/camera=stereo task=radial3d controller=dm_cb3d
defaults:
  - cerebellum
  - _self_

name: cerebellum3d

populations:
  MF:
    assemblies: ["JS_theta_{joints}", "JS_theta_dot_{joints}", TS_x_dot_ref_1, TS_x_dot_ref_2, TS_x_dot_ref_3]
  PC:
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]
  IO:
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]
  DCN:
    assemblies: [x_pos, x_neg, y_pos, y_neg, z_pos, z_neg]

projections:
  PC_DCN:
    connector:
      assembly_map: {x_pos: x_neg, x_neg: x_pos, y_pos: y_neg, y_neg: y_pos, z_pos: z_neg, z_neg: z_pos}
