"""summary.schema.json: real summaries validate (every one the suite writes is checked in conftest), and
the schema is not vacuous: a summary that loses a field, or changes a type or a sign convention's range,
does not."""

from __future__ import annotations

import copy
import json

from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.storage.summary_schema import summary_problems, summary_schema


def _written(make_cfg, tmp_path, *overrides: str) -> dict:
    cfg = make_cfg(*overrides, "controller=jacobian", "figures=false", "log_mcap=false", "progress=false")
    run_experiment(cfg, tmp_path)
    return json.loads((tmp_path / "summary.json").read_text())


def test_reaching_and_contour_summaries_validate_and_broken_ones_do_not(make_cfg, tmp_path) -> None:
    reaching = _written(make_cfg, tmp_path / "radial", "task=radial", "task.n_targets=2", "task.repetitions=1")
    contour = _written(make_cfg, tmp_path / "contour", "task=contour")
    assert summary_problems(reaching) == [] and summary_problems(contour) == []
    assert reaching["job"] == contour["job"] == "servo"
    broken = {
        "a reaching run without its reaches": lambda s: s.pop("reaches"),
        "a seed that is not an integer": lambda s: s.update(seed="0"),
        "a success rate above 1": lambda s: s.update(success_rate=1.5),
        "a reach without its deviation": lambda s: s["reaches"][0].pop("max_deviation_mm"),
        "an unknown job": lambda s: s.update(job="servoo"),
        "no provenance": lambda s: s.pop("provenance"),
        "a provenance without its commit": lambda s: s["provenance"].pop("git_commit"),
    }
    for what, breaking in broken.items():
        summary = copy.deepcopy(reaching)
        breaking(summary)
        assert summary_problems(summary), what
    no_curve = copy.deepcopy(contour)
    no_curve.pop("max_error_mm")
    assert any("max_error_mm" in p for p in summary_problems(no_curve))


def test_every_field_of_the_schema_says_what_it_is() -> None:
    """The schema documents the sign convention once, at the top, where runs/README.md points."""
    schema = summary_schema()
    assert "positive when the cerebellum lowers the metric" in schema["description"]
    paper = schema["$defs"]["paper"]["properties"]
    for condition in ("without_cb", "with_cb", "untrained_cb", "trained_cb"):
        assert paper[condition]["description"]
