# A rectified stereo rig in the mono camera's place (robot/camera=stereo; robot/stereo_camera.py): two cameras
# with the robot file's intrinsics (width, height, focal_px), pixel noise and delay, `baseline` apart along the
# image's x axis; the marker is triangulated from its two pixels (linear DLT), without using the plane.
kind: stereo
baseline: 0.12          # m; Stereolabs ZED 2's. At the UR3's 0.9 m with f = 1300 px and 0.2 px noise per view the
                        # depth error is Z²/(f·B)·√2·σ ≈ 1.5 mm (0.10 mm across the view); benchmarks/stereo_depth.py
