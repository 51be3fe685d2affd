# A cerebellum that reaches what its granule cells hold (issue 23): the same populations, wiring and neuron
# types as the paper's, with three changes to how it is taught and read, each measured offline with
# `python benchmarks/cerebellum_probe.py --iterations 8000 --stages controller/cb=lms` (README, "A cerebellum
# that learns what its granule cells hold"):
#   controller/cb=lms
coding:
  # The Marr–Albus–Ito rule (network/taught_plasticity.py): a parallel fibre's change is paired with the
  # climbing-fibre spikes onto its PC, less a balanced non-associative term per PF spike.
  teaching: climbing_fibre
  # The olive fires tonically and the error moves its two assemblies apart (α± = α_IO_max/2·(1 ± e/1.0)), so
  # each change is in proportion to the error: least mean squares instead of the paper's sign rule, whose
  # step sets its jitter (its steady state hovered ~0.1 of the speed around the answer, measured).
  io_tonic: true
  io_full_scale: 1.0        # an error of one task speed takes an assembly to α_IO_max (errors are mostly < 0.5)
  # 240-ms windows: counts three times the paper's 80 ms, so that a PC's count follows its drive (r² 0.68 at
  # 80 ms, 0.87 at 240 ms) and a DCN assembly follows its PCs (0.64–0.76 → 0.85–0.93). The network is
  # simulated, not run in real time, so the camera's period stays 80 ms.
  window_ms: 240
  # α_IO_max 16.7 Hz keeps the paper's c_max = 4 climbing-fibre spikes per IO neuron per teaching window (50 Hz
  # × 80 ms); the tonic rate is then 8.3 Hz, inside the real olive's 1–10 Hz.
  io_rate_hz: 16.667
  # The step per (PF spike, CF spike) pair. 0.04 (the default) learns fast and settles 0.03–0.05 lower;
  # 0.01 rises to its floor within ~6000 iterations (measured).
  cf_gain: 0.01
  # The decode's full scale ẋ_max: at 2.5 the largest motions need the PCs to fire their DCN to silence and
  # the prediction's slope at the top fifth of |ẋ| fell to 0.72; at 4 the slope is 0.9 and the PCs stay in
  # their graded range (measured; 6 amplifies the count noise: R² x 0.72).
  x_dot_max: 4.0
# The output stage keeps the paper's wiring. Giving each DCN its own half of its assembly's PCs and IO
#   network.populations.DCN.assembly_size=16 network.projections.PC_DCN.connector.pair_probability=0.5
#   network.projections.PC_DCN.weight=-10 network.projections.IO_DCN.connector.pair_probability=0.5
#   network.projections.IO_DCN.weight=3.4
# halves the decode's noise and raises the offline R² by 0.02–0.03 on every seed (0.85 / 0.90 on seed 0), but
# in the loop it is worse at D = 4 (radial 20 mm/s, seeds 20–24: trained / untrained 0.80 against 0.65) and
# the same at D = 8 (0.56 against 0.57): measured, README "A cerebellum that learns what its granule cells hold".
babbling:
  # The forward model is taught where the command varies before any task (control/cerebellum_babbling.py).
  iterations: 4000
