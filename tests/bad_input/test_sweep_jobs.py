"""The preflight lists a basic sweep's jobs as Hydra's BasicSweeper will run them (its private
``split_arguments`` is the reference here, the preflight itself uses only Hydra's public override API)."""

from __future__ import annotations

import pytest
from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser

from cerebellum_lab.guards.preflight import _basic_sweep_jobs


@pytest.mark.parametrize("overrides", [
    ["seed=0,1,2", "task=radial,contour"],
    ["robot.camera.delay_periods=range(0,8,2)", "seed=3", "task.speed=0.01,0.02"],
    ["seed=0,1", "task=radial", "seed=5,6,7"],  # a key given twice: its last value, at its first place
    ["+paper.held_out.rotation_deg=10,20", "lesion=io,pc", "~figures"],
    ["x='a,b'", "y=[1,2]", "z=1,2"],
])
def test_the_jobs_are_the_basic_sweepers(overrides) -> None:
    parsed = OverridesParser.create().parse_overrides(overrides)
    expected = [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]
    assert _basic_sweep_jobs(parsed) == expected
