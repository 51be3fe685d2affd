"""Every command's entry point, and nothing below them imports this package or ``cerebellum_lab.guards``.

=========================== ==================================== ==============================================
command                     module                               what it runs
=========================== ==================================== ==============================================
``cerebellum-lab``          :mod:`~cerebellum_lab.apps.main`     one run or a Hydra sweep (``jobs.runner``)
``cerebellum-lab-network``  :mod:`~cerebellum_lab.apps.network`  a network alone (``jobs.network_run``)
``cerebellum-lab-paper``    :mod:`~cerebellum_lab.apps.paper`    the paper suite (``jobs.paper_suite``)
``cerebellum-lab-report``   :mod:`~cerebellum_lab.apps.report`   the report of paper runs (``analysis.report``)
``cerebellum-lab-aggregate`` :mod:`~cerebellum_lab.apps.aggregate` a sweep's table over seeds (``analysis``)
``cerebellum-lab-export``   :mod:`~cerebellum_lab.apps.export`   a run folder to NWB (``export``)
``cerebellum-lab-grade-dm`` :mod:`~cerebellum_lab.apps.grade_dm` a DM checkpoint's grade, or learning curves
``cerebellum-lab-replay``   :mod:`~cerebellum_lab.apps.replay`   a NeMo case on this engine (``network``)
=========================== ==================================== ==============================================

The two Hydra apps start through :mod:`~cerebellum_lab.apps.hydra_start`; a sweep's console on Ray and submitit
is :mod:`~cerebellum_lab.apps.sweep_console` (a Hydra callback).
"""
