# One fixed pinhole camera facing the arm's plane (robot/camera=mono, the default; robot/camera.py): a pixel's
# ray meets the known marker plane. The intrinsics, the pose and the delay are the robot file's camera: keys.
kind: mono
baseline: null          # the stereo rig's only
