# The cerebellar output cut: x_dot_cereb = 0 (the network still runs). Theory: the Smith predictor has
# no prediction; the controller is the DM with a predictor that predicts nothing.
kind: dcn
fraction: 0.0
