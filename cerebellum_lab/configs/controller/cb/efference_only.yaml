# The forward model without the reference: the mossy fibres carry the joint angles θ and the DM's command θ̇
# (its efference copy) only, not ẋ_ref. In the loop the Smith correction makes ẋ ≈ ẋ_ref, so a cerebellum that
# reads ẋ_ref can learn that shortcut; one that reads only (θ, θ̇) must learn J(θ)·θ̇ itself.
#   controller/cb=efference_only
coding:
  inputs: [theta, theta_dot]
network:
  populations:
    MF:
      assemblies: ["JS_theta_{joints}", "JS_theta_dot_{joints}"]
