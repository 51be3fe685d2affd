# Ideal map + classical Smith predictor with the true model:
# x_fb = x_s(k) + x_model(k) - x_model(k - D)  (delayed reading + model displacement over the last D commands).
defaults:
  - /schema/controller/smith@_here_
  - _self_

name: smith
delay_periods: ${renamed_from:delay,${robot.camera.delay_periods}}   # control periods the predictor
                               # compensates; follows the camera delay (override to study a mismatched predictor)
delay: null                    # the old name of delay_periods
