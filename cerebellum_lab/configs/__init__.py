"""The project's Hydra configs, shipped as package data so that an installed wheel finds them.

Hydra reaches them as ``pkg://cerebellum_lab.configs`` (its search path); a user's own folder given with
``--config-dir`` comes first in that path and so overrides any file here. In a source checkout the
top-level ``configs/`` is a link to this folder.
"""
