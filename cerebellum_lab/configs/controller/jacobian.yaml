# Ideal differential map: theta_dot = J(theta)^-1 * TG(x_d, x_s) with Pinocchio's Jacobian, no delay compensation.
defaults:
  - /schema/controller/jacobian@_here_
  - _self_

name: jacobian
