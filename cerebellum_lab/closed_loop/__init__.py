"""The closed loop: tasks and their supervisor, the run's objects (robot, plant, camera, controller),
one control period after another, the metrics and the summary of a run, and one run into a folder.

Uses robot, control, recording and config; knows nothing of spiking kernels (controllers come from the
registry in ``cerebellum_lab.control``) nor of the jobs that combine runs.
"""
