"""Self-tuning with Optuna through Hydra: the search space, the study, the preset of the best values.

The Hydra plugin (``hydra_plugins/cerebellum_lab_optuna_sweeper``, ``hydra/sweeper=optuna``) is a thin
shell around this package: :mod:`~cerebellum_lab.tuning.space` turns the sweeper's settings and Hydra's
override grammar (``interval``, ``tag(log, interval(...))``, ``range``, ``choice``) into Optuna
distributions (and gives the preflight the jobs to check before anything starts);
:mod:`~cerebellum_lab.tuning.study` runs the study: Optuna asks, Hydra's launcher runs the jobs, Optuna
is told, in batches, with a progress line after each, until ``n_trials`` or ``max_wall_s``.
"""
