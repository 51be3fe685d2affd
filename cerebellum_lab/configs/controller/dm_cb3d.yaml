# The paper's full system for the spatial arm (robot=ur3_spatial, issue 27): controller=dm_cb with a 3-D
# differential map and the 3-D cerebellum (network/cerebellum3d.yaml: an ẋ_ref mossy-fibre assembly and a push-pull
# PC/IO/DCN pair per world axis). Every other value, and its reason, is dm_cb's.
#   cerebellum-lab robot=ur3_spatial task=radial3d controller=dm_cb3d
#
# The DM is the better map in 3-D (controller/dm3d.yaml: the gain field over the three joints and a sphere of
# directions), not the paper's map with one more ẋ assembly (controller/dm_paper3d.yaml): on task=radial3d at
# D = 0 the paper's 3-D map reached 5 of 14 targets after its 3000 babbling iterations, 4 after 6000 and none after
# 12 000 (its gain decays with training, measured, README "A servo like the UR3's, a stereo rig, and the arm in
# 3-D"), so the experiments would measure that map's failure rather than the cerebellum. The paper's map, one
# override away: controller@controller.dm=dm_paper3d.
defaults:
  - dm_cb
  - override /controller@dm: dm3d
  - override /network@cb.network: cerebellum3d
  - _self_
