# The UR3 of the paper, reduced to shoulder_lift + elbow moving in a vertical plane, seen by a fixed camera.
# Plane coordinates (task space): x = x_world (horizontal, away from the robot), y = z_world (up), metres,
# origin at base_link; the marker plane is y_world = 0.19425 m (d4 + d6).
defaults:
  - /schema/robot/ur3@_here_
  - camera: mono              # robot/camera: mono (the plane's ray) or stereo (a triangulating rig)
  - servo: ideal             # robot/servo: ideal (first-order lag) or speedj (the UR controller's ramp)
  - _self_

name: ur3_planar
model: ur3_planar          # kinematics: the UR3's URDF (example-robot-data) reduced by Pinocchio to 2 planar joints
control_period: 0.08        # s; one network iteration of the paper (inputs presented for 80 ms)
locked_posture_deg:
  shoulder_pan_joint: 0.0   # pan 0 -> both free axes are parallel to world y: the tool moves in the x-z plane
  wrist_1_joint: -90.0      # the usual UR "home" wrist angle; only shifts the marker by d5 in a fixed direction
  wrist_2_joint: 0.0        # tool0's z axis (the marker's normal) points to +y, i.e. at the camera
  wrist_3_joint: 0.0        # rotation about the marker normal: irrelevant to its position
shoulder_range_deg: [-110.0, -30.0]   # the paper's motion range of the shoulder (UR joint convention)
elbow_range_deg: [60.0, 150.0]        # the paper's elbow range; excludes the elbow-straight singularity
speed_limit: 1.0            # rad/s per joint; safety cap well below UR3's 3.14 rad/s. Servoing needs ~0.02-0.1 rad/s,
                            # so it only bites on a bad (untrained) map's outliers; the whole vector is scaled
lag_time_constant: 0.04     # s; first-order velocity lag of the joint drives (speedj ramp + servo), half a period:
                            # visible in the loop but far below the camera delay the Smith predictor targets
workspace_margin_deg: 5.0   # targets and paths must be reachable with every joint >= 5 deg inside its range,
                            # so overshoot near the edge does not run into a joint stop

camera:
  width: 1280               # px; a common machine-vision sensor (SXGA 1280x1024)
  height: 1024              # px
  focal_px: 1300.0          # px; with distance 0.9 m the image covers 0.89 m x 0.71 m on the plane: the whole
                            # joint-limited workspace (0.41 m x 0.64 m) with margin; 0.69 mm per pixel
  distance: 0.9             # m from the marker plane, optical axis perpendicular to it (fronto-parallel)
  view_center: [0.266, 0.293]   # plane point on the optical axis: the centre of the workspace's bounding box
  noise_px: 0.2             # px, Gaussian std of the marker centroid (colour-blob trackers: 0.1-0.3 px) ~0.14 mm
  quantization_px: 0.1      # px; the tracker reports centroids on a 0.1 px grid (sub-pixel blob centroid)
  delay_periods: ${renamed_from:delay,0}   # camera latency D in control periods (0.08 s each), 0 unless
                            # given; the Smith predictor's target. Sweep it: robot.camera.delay_periods=0,1,2,3,5
  delay: null               # the old name of delay_periods, still accepted (robot.camera.delay_periods=2)
encoder:
  delay_periods: ${renamed_from:delay,0}   # encoder latency in control periods; UR encoders arrive within one
                            # 8 ms robot cycle, far below one 80-ms period
  delay: null               # the old name of delay_periods
