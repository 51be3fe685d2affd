"""The jobs: one closed-loop run (``runner``: the config plain once, ``check_job``), the job kinds (``kinds``:
servo, dm_babbling, paper), preparing a controller (``preparation``), the paper's experiments (``paper``,
``paper_config``, ``paper_measures``, ``paper_suite``), DM babbling and grading (``dm_babbling``, ``dm_grading``,
``dm_curve``), the forward-model probe, and the checks every job makes before it starts (``job_checks``).
Their commands are in :mod:`cerebellum_lab.apps`.
"""
