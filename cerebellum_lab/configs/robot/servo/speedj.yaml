# The UR controller's speedj (robot/servo=speedj): "Accelerate linearly in joint space and continue with constant
# joint speed" (URScript speedj(qd, a, t); ur_rtde RTDEControlInterface::speedJ(qd, acceleration = 0.5,
# time = 0.0)). The velocity ramps along a straight line in joint space to the command, the leading axis at
# `acceleration`, the others in proportion (robot/servo.py). robot.lag_time_constant is not used: the ramp is the lag.
kind: speedj
acceleration: 0.5       # rad/s² of the leading axis: ur_rtde's default for speedJ. At the paper's joint speeds
                        # (~0.02-0.1 rad/s) a change of command takes 0.04-0.2 s, half to two control periods:
                        # a lag of the order of the ideal servo's 0.04 s, but one that grows with the change
latency_periods: 0      # control periods a command waits before the servo acts on it. 0: ur_rtde streams speedJ
                        # over RTDE at the controller's 125 Hz (CB3; 500 Hz e-Series), so a command acts within
                        # 8 ms, a tenth of one 80-ms period; set 1 or more for a stack that adds a period's delay
