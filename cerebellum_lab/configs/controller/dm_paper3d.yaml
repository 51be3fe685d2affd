# The paper's differential map for the spatial arm (robot=ur3_spatial, issue 27): controller=dm_paper with one
# ẋ input assembly per world axis (x, y, z) beside the θ assemblies, babbled as the paper babbles.
#   cerebellum-lab robot=ur3_spatial task=radial3d controller=dm_paper3d
defaults:
  - dm_paper
  - _self_

network:
  populations:
    input:
      assemblies: [x_dot_1, x_dot_2, x_dot_3, "theta_{joints}"]   # the world's ẋ, then θ_1 … θ_n
reliable_region:            # where the map is trusted to reach: the 3-D star of task=radial3d
  center: [0.30, 0.19, 0.20]
  radius: 0.10
