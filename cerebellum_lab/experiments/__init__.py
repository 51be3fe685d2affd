"""Experiments: tasks, metrics, the closed loop, run folders and summaries (uses robot, control, recording).

Knows nothing of spiking kernels: controllers are built through the registry in ``cerebellum_lab.control``.
"""
