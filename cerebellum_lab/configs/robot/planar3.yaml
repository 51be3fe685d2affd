# A toy 3-joint planar arm (links of 0.2, 0.15 and 0.1 m), in closed form: it shows that the loop, the
# tasks, the camera and the classical controllers work for any number of joints. With 3 joints and a
# 2-D task the arm is redundant; the Jacobian controller takes the minimum-norm joint velocity.
#   cerebellum-lab robot=planar3 controller=jacobian task.center=[0.27,0.0] task.radius=0.04
defaults:
  - /schema/robot/link_chain@_here_
  - camera: mono              # robot/camera: mono (the plane's ray) or stereo (a triangulating rig)
  - servo: ideal             # robot/servo: ideal (first-order lag) or speedj (the UR controller's ramp)
  - _self_

name: planar3
model: link_chain
runs_folder: planar3/               # its runs land in runs/planar3/<task>/<controller>/, apart from the UR3's
link_lengths: [0.2, 0.15, 0.1]      # m, base to marker
joint_names: [joint_1, joint_2, joint_3]
joint_range_deg:                    # each joint relative to the previous link; elbow-up only, no straight arm
  - [10.0, 80.0]
  - [-120.0, -20.0]
  - [-90.0, 0.0]
base: [0.0, 0.0]                    # m, the first joint in plane coordinates
control_period: 0.08                # s, as the UR3's (one network iteration of the paper)
speed_limit: 1.0                    # rad/s per joint
lag_time_constant: 0.04             # s, first-order lag of the drives
workspace_margin_deg: 5.0           # targets must be reachable with every joint 5° inside its range

camera:
  width: 1280
  height: 1024
  focal_px: 1300.0
  distance: 0.9
  view_center: [0.245, 0.1]         # m, the centre of the workspace's bounding box (0.40 m x 0.63 m)
  noise_px: 0.2
  quantization_px: 0.1
  delay_periods: ${renamed_from:delay,0}   # as robot/ur3.yaml
  delay: null
encoder:
  delay_periods: ${renamed_from:delay,0}
  delay: null
