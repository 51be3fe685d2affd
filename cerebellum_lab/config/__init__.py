"""The config's types and rules: the typed schemas Hydra merges the YAML onto (``schema``) and the range
checks types cannot express (``validate``). The numbers themselves live in ``configs/*.yaml``.
"""
