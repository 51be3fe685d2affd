"""How many of the suite's experiments run at once by default (``cerebellum-lab-paper`` without ``--jobs``)."""

import os

import pytest

from cerebellum_lab.jobs.paper_suite import default_jobs, usable_cores


@pytest.mark.parametrize(("runs", "per_seed", "cores", "jobs"), [
    (3, 3, 2, 3),     # one seed on 2 cores: all three share them (two at a time leave one running alone)
    (15, 3, 2, 3),    # five seeds on 2 cores: a seed's worth at a time, not 15 processes on 2 cores
    (15, 3, 16, 15),  # a big machine: every run at once
    (1, 1, 2, 1),     # --only one experiment: one process
    (2, 1, 16, 2),    # never more processes than runs
    (3, 3, 1, 3),
])
def test_default_jobs(runs, per_seed, cores, jobs):
    assert default_jobs(runs, per_seed, cores) == jobs


def test_usable_cores_are_those_the_process_may_run_on():
    assert 1 <= usable_cores() <= (os.cpu_count() or 1)
    if hasattr(os, "sched_getaffinity"):
        assert usable_cores() == len(os.sched_getaffinity(0))
