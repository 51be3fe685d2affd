# Ideal differential map: theta_dot = J(theta)^-1 * TG(x_d, x_s) with Pinocchio's Jacobian, no delay compensation.
defaults:
  - jacobian_schema
  - _self_

name: jacobian
