# The inferior olive lesioned: no climbing-fibre teaching, so nothing is learnt. Theory (Marr-Albus-Ito):
# the forward model never forms; trained CB = untrained CB.
kind: io
fraction: 0.0
