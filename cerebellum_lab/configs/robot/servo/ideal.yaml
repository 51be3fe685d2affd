# The ideal servo (robot/servo=ideal, the default): the joint velocity follows the command with the first-order
# lag robot.lag_time_constant (robot/servo.py). Every planar experiment's numbers in the README were made with it.
kind: ideal
acceleration: null      # speedj's only
latency_periods: 0      # speedj's only
