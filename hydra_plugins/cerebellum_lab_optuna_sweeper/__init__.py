"""Hydra sweeper plugin of cerebellum-lab: an Optuna study as ``hydra/sweeper=optuna``.

The published ``hydra-optuna-sweeper`` pins ``optuna<3``, whose SQLite storage fails under SQLAlchemy 2;
this one is written against Optuna 5. ``config`` registers the settings (``hydra/sweeper=optuna``,
``hydra/sweeper/sampler=tpe|random``); ``optuna_sweeper`` is the plugin; the work is done by
:mod:`cerebellum_lab.tuning`. Do not install ``hydra-optuna-sweeper`` beside it: it registers the same
names.
"""
