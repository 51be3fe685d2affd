# The cerebellum's hand-chosen free parameters: the values written, with the reasons and measurements
# behind them, in configs/controller/dm_cb.yaml (controller.cb.coding.*) and configs/network/cerebellum.yaml
# (controller.cb.network.*). This preset changes nothing; it is the default of the group.
#   controller/cb=hand     (the default)     controller/cb=tuned     (the Optuna study's best, if written)
#   controller/cb=paper    (the paper's, pinned)     controller/cb=lms     (the tonic olive's least mean squares)
# A preset of this group (configs/controller/cb/) is merged at controller.cb after dm_cb.yaml, so its
# keys read as there: coding.io_rate_hz, network.plasticity.pf_stdp.S_b, network.populations.PC.bias, …
{}
