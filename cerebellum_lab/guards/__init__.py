"""The command line's side of bad input: one-line refusals with exit 2 (``one_line``), argument parsing that
refuses in one line (``arguments``), the checks of every job before Hydra starts (``preflight``) and of the
launchers (``launcher_checks``). Only the apps (``cerebellum_lab.apps``) import this package; what a job needs
while it runs (interrupts, resource limits, run folders) is in ``cerebellum_lab.runtime``.
"""
