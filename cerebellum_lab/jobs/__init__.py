"""Jobs and their command lines: one closed-loop run (``runner``), the paper's experiments (``paper``,
``paper_suite``), DM babbling and grading (``dm_babbling``, ``dm_grade``), the forward-model probe, and
the checks every job makes before it starts (``job_checks``).
"""
