# A deliberately coarse map standing in for the untrained spiking DM: J^-1(theta) g(theta) Rot(phi(theta)),
# phi and g smooth seeded fields over joint space (sums of low-frequency sinusoids, |field| <= amplitude).
defaults:
  - /schema/controller/coarse@_here_
  - _self_

name: coarse
rotation_amplitude_deg: 25.0   # deg; the paper's untrained reaches bend visibly but converge; the direction feedback
                               # converges for any rotation < 90 deg, 25 deg gives cm-scale bows on a 10 cm reach
gain_amplitude: 0.3            # +-30 % speed error: a map learned from motor babbling is off in gain too
n_modes: 4                     # sinusoids per field: a few, so the error changes over the workspace, not locally
max_wavenumber: 2              # <= 2 periods across each joint range: low-frequency, like a coarse learned map
