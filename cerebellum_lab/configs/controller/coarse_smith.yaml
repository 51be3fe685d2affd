# The coarse map with the true-model Smith predictor: the classical analogue of DM + CB.
defaults:
  - /schema/controller/coarse_smith@_here_
  - _self_

name: coarse_smith
rotation_amplitude_deg: 25.0   # as controller/coarse.yaml
gain_amplitude: 0.3            # as controller/coarse.yaml
n_modes: 4                     # as controller/coarse.yaml
max_wavenumber: 2              # as controller/coarse.yaml
delay_periods: ${renamed_from:delay,${robot.camera.delay_periods}}   # as controller/smith.yaml
delay: null                    # the old name of delay_periods
