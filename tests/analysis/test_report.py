"""cerebellum-lab-report on a real (small) paper run: tables traceable to summary.json, figures, bad folders."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cerebellum_lab.analysis import paper_figures as pf
from cerebellum_lab.apps.report import main
from cerebellum_lab.storage.run_dir import read_summary

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report(small_paper_run: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str]:
    """(output folder, exit code, stdout) of one report over the small run."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("report")
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        rc = main([str(small_paper_run), "--out", str(out)])
    return out, rc, stdout.getvalue()


def test_report_tables_carry_the_summary_numbers(small_paper_run: Path, report: tuple[Path, int, str]) -> None:
    out, rc, stdout = report
    assert rc == 0
    summary = read_summary(small_paper_run)
    data = json.loads((out / "report.json").read_text())
    (entry,) = data["runs"]
    assert entry["experiment"] == "radial"
    assert entry["seed"] == summary["seed"] and entry["camera_delay"] == summary["camera_delay"]
    assert entry["wall_time_s"] == summary["wall_time_s"]
    # absolute numbers copied unchanged; the comparison shows the reductions with the summary's own sign
    assert entry["absolute"]["with_cb"]["mean_max_deviation_mm"] == summary["with_cb"]["mean_max_deviation_mm"]
    assert entry["absolute"]["without_cb"] == summary["without_cb"]
    rows = {r["source"]: r for r in entry["comparison"]}
    dev = rows["reduction.max_deviation_reduction_pct"]
    assert dev["measured"] == summary["reduction"]["max_deviation_reduction_pct"]
    assert dev["paper"] == 55.0 and dev["paper_sd"] == 35.0
    assert rows["reduction.reach_time_reduction_relative_to_with_cb_pct"]["measured"] == \
        summary["reduction"]["reach_time_reduction_relative_to_with_cb_pct"]
    assert set(entry["snapshots"]) == {"0", "1", "2"}  # rounds with the CB (0: the DM alone)
    md = (out / "report.md").read_text()
    assert f"{summary['without_cb']['mean_max_deviation_mm']:.2f}" in md
    assert "55.0 % ± 35.0 %" in md and "+120.0 % (printed as −120.0 %)" in md and "apparent convention" in md
    assert "−55.0 %" not in md  # one sign convention: the paper's reductions are shown as reductions
    assert "Report folder:" in stdout and "max deviation reduction" in stdout


def test_the_two_dms_side_by_side(small_paper_run: Path, small_paper_run_best_dm: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    """paper_dm=best records its map; a report over both runs puts each DM's numbers in a column of its
    own, each the number of that run's own comparison; a report of one DM has no such table."""
    from cerebellum_lab.analysis.report import comparison_cells, dm_comparison

    paper, best = read_summary(small_paper_run), read_summary(small_paper_run_best_dm)
    assert paper["dm_network"] == "differential_map" and best["dm_network"] == "dm_conjunctive"
    assert best["without_cb"] != paper["without_cb"]  # another map: the DM alone reaches differently
    assert main([str(small_paper_run), str(small_paper_run_best_dm), "--out", str(tmp_path / "r")]) == 0
    entries = json.loads((tmp_path / "r" / "report.json").read_text())["runs"]
    header, rows = dm_comparison(entries)
    assert header == ["experiment", "quantity", "ours, paper's DM", "ours, DM dm_conjunctive", "paper"]
    by_network = {e["dm_network"]: {c[0]: c[1] for c in comparison_cells(e)} for e in entries}
    assert rows and all(r[2] == by_network["differential_map"].get(r[1], "–") for r in rows)
    assert all(r[3] == by_network["dm_conjunctive"].get(r[1], "–") for r in rows)
    assert "## The paper's DM and the better map" in (tmp_path / "r" / "report.md").read_text()
    assert "The paper's DM and the better map:" in capsys.readouterr().out
    assert dm_comparison([e for e in entries if e["dm_network"] == "differential_map"]) is None


def test_random_targets_lie_where_the_dm_is_trusted() -> None:
    """paper.targets_in_dm_region: the paper's DM draws its random targets in its 15-cm region, the better
    map over the whole workspace (controller.dm.reliable_region)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from cerebellum_lab.config.schema import register_schemas
    from cerebellum_lab.jobs.paper_config import validate_paper_config
    from cerebellum_lab.jobs.runner import check_job
    from cerebellum_lab.paths import CONFIG_DIR

    register_schemas()
    regions = {}
    for choice in ("paper", "best"):
        with initialize_config_dir(str(CONFIG_DIR), version_base="1.3"):
            plain = OmegaConf.to_container(compose("config", ["experiment=paper/random_reach", f"paper_dm={choice}"]),
                                           resolve=True)
        check_job(plain)  # the runner checks the job, then the experiment checks its config again
        validate_paper_config(plain)
        regions[choice] = plain["task"]["region"]
    assert regions["paper"] == {"center": [0.315, 0.2], "radius": 0.15}
    assert regions["best"] == {"center": None, "radius": None}


def test_report_draws_and_links_every_figure(report: tuple[Path, int, str]) -> None:
    out, rc, _ = report
    assert rc == 0
    entry = json.loads((out / "report.json").read_text())["runs"][0]
    assert [Path(f).stem for f in entry["figures"]] == list(pf.FIGURES["radial"])
    md = (out / "report.md").read_text()
    for f in entry["figures"]:
        path = out / f
        assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000
        assert f"]({f})" in md


def test_row_labels_name_the_folder_that_tells_runs_apart() -> None:
    """cerebellum-lab-paper names each experiment's folder after it: "radial (radial)" said nothing."""
    from cerebellum_lab.analysis.report import folder_label, run_label

    suite = "/w/runs/paper/2026-12-16_08-48-24"
    assert folder_label(f"{suite}/radial", "radial") == "radial (2026-12-16_08-48-24)"
    assert folder_label(f"{suite}/seed_3/contour", "contour") == "contour (seed_3)"
    assert folder_label("/w/runs/radial/dm_cb/2026-12-16_10-45-36", "radial") == "radial (2026-12-16_10-45-36)"
    assert run_label({"run_dir": f"{suite}/random_reach", "experiment": "random_reach"}) == \
        "random_reach (2026-12-16_08-48-24)"


def test_non_paper_folder_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    servo = tmp_path / "servo_run"
    servo.mkdir()
    (servo / "summary.json").write_text(json.dumps({"task": "radial", "controller": "dm"}))
    assert main([str(servo), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(servo) in err[0] and "not a paper run" in err[0]
    assert not (tmp_path / "out").exists()  # checked before anything is written


def test_missing_files_exit_2(small_paper_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(tmp_path / "nowhere")]) == 2
    assert str(tmp_path / "nowhere") in capsys.readouterr().err
    broken = tmp_path / "broken"
    shutil.copytree(small_paper_run, broken, ignore=shutil.ignore_patterns("log.mcap", "cache"))
    assert main([str(small_paper_run), str(broken), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(broken) in err[0] and "log.mcap" in err[0]


def test_console_script_is_installed(tmp_path: Path) -> None:
    exe = Path(sys.executable).parent / "cerebellum-lab-report"  # the venv's, not whatever PATH finds
    if not exe.is_file():
        pytest.skip("cerebellum-lab-report not on PATH (pip install -e .)")
    done = subprocess.run([str(exe), str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and str(tmp_path) in done.stderr


def test_the_default_folder_lies_under_the_working_folder_and_is_unique(small_paper_run, tmp_path, monkeypatch) -> None:
    """Without --out, a report goes to ./runs/report/<time with microseconds>/, like every command's output (not
    into the package's folder, and not a name holding a literal '%f', which two reports in one second shared)."""
    monkeypatch.chdir(tmp_path)
    assert main([str(small_paper_run)]) == 0
    assert main([str(small_paper_run)]) == 0
    made = sorted((tmp_path / "runs" / "report").iterdir())
    assert len(made) == 2 and all("%f" not in folder.name for folder in made)
    assert all((folder / "report.md").is_file() for folder in made)
