# The UR3 in 3-D (issue 27; the paper's closing remark: "non-planar motions need to be studied"): shoulder pan,
# shoulder lift and elbow move, the wrist is locked (Pinocchio's reduced model of example-robot-data's URDF).
# Task space: the marker's world position (x, y, z), m; a stereo rig looks along −y at the arm, as the mono
# camera of robot=ur3 does, and triangulates the depth it cannot see from one view.
#   cerebellum-lab robot=ur3_spatial task=radial3d controller=jacobian
defaults:
  - /schema/robot/ur3_spatial@_here_
  - camera: stereo            # one camera cannot see depth: the rig is required (config/validate.py refuses mono)
  - servo: ideal
  - _self_

name: ur3_spatial
model: ur3_spatial
runs_folder: ur3_spatial/   # its runs land apart from the planar UR3's
control_period: 0.08        # s, as the planar UR3's
locked_posture_deg:
  wrist_1_joint: -90.0      # as robot=ur3: the marker's normal points at the camera at pan 0
  wrist_2_joint: 0.0
  wrist_3_joint: 0.0
# Joint ranges. The UR3's datasheet allows ±360° on every joint; these keep the paper's planar ranges and add a
# pan wedge facing the camera:
pan_range_deg: [-30.0, 30.0]          # the marker swings ±0.17 m in depth (y) and stays in both views; a wider
                                      # pan turns the marker's face away from the rig
shoulder_range_deg: [-110.0, -30.0]   # the paper's (robot=ur3)
elbow_range_deg: [60.0, 150.0]        # the paper's; excludes the elbow-straight singularity
speed_limit: 1.0            # rad/s per joint, as robot=ur3
lag_time_constant: 0.04     # s, as robot=ur3
workspace_margin_deg: 5.0   # as robot=ur3

camera:                     # the planar UR3's sensor and pose (robot=ur3), one rig in its place
  width: 1280
  height: 1024
  focal_px: 1300.0
  distance: 1.2             # m from the plane y = 0.19425 (the marker at pan 0): at the planar UR3's 0.9 m the pan
                            # brings the marker to 0.69 m from the rig, out of the image; at 1.2 m every joint-
                            # limited pose is in both views (config/validate.check_camera_view), depths 1.0-1.46 m
  view_center: [0.266, 0.293]
  noise_px: 0.2
  quantization_px: 0.1
  delay_periods: ${renamed_from:delay,0}
  delay: null
encoder:
  delay_periods: ${renamed_from:delay,0}
  delay: null
