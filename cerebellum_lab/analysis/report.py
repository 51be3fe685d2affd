"""``cerebellum-lab-report RUN_DIR... [--out DIR]``: the paper's figures beside ours, from paper run folders.

For each paper run folder (``cerebellum-lab experiment=paper/...``) the report reads ``summary.json``
and writes to ``--out`` (default ``runs/report/<time>/``):

- ``report.md``: per run a comparison table (ours vs the paper's printed numbers, and the headline
  that decides whether the cerebellum's *learning* helps: trained_cb / untrained_cb on held-out
  targets), the absolute metrics of the four conditions (DM alone, DM + CB learning online, untrained
  and trained-then-frozen CB on held-out targets), the forward-model probe, the radial snapshots,
  the wall time per phase and links to the figures;
- ``report.json``: the same tables as data (values copied from ``summary.json`` unchanged, so a
  number in the report can always be traced back to the run);
- ``<experiment>_<run folder name>/*.png``: every figure of :func:`~cerebellum_lab.analysis.paper_figures.draw_all`.

Sign convention, one for the summaries, the report and the paper's numbers beside ours: a reduction
is ``100 (without − with) / without``, positive when the cerebellum makes the metric smaller (the
paper prints its reductions as negative changes, "−31 %"; the report shows them as reductions, 31 %,
and says so once at the top).  ``summary.schema.json`` states the same.

All folders are checked before anything is written: a folder that is not a paper run, or lacks a
file the report needs, is named in one line on stderr and the exit code is 2.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cerebellum_lab.analysis import paper_figures as pf
from cerebellum_lab.analysis.paper_runs import is_contour
from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.storage.file_checks import inside
from cerebellum_lab.storage.run_dir import LOG, SUMMARY

#: Phase folders a paper run must have, for the figures and the per-phase numbers.
REQUIRED_PHASES = ("without_cb", "with_cb")
#: The conditions of a paper run's summary (the held-out ones are absent from older runs).
CONDITIONS = ("without_cb", "with_cb", "untrained_cb", "babbled_cb", "trained_cb", "without_cb_held_out")
CONDITION_LABELS = {"without_cb": "DM alone", "with_cb": "DM + CB (learning)",
                    "untrained_cb": "untrained CB (held-out)", "trained_cb": "trained CB, frozen (held-out)",
                    "without_cb_held_out": "DM alone (held-out)",
                    "babbled_cb": "babbled CB, before the task (held-out)"}

Row = dict[str, Any]


def _pct(x: float | None, sd: float | None = None) -> str:
    if x is None:
        return "–"
    if round(x, 1) == 0:
        x = 0.0  # no "−0.0 %"
    text = f"{x:+.1f} %".replace("-", "−")
    if sd is not None:
        text += f" ± {sd:.1f} %"
    return text


def _num(x: Any, fmt: str = ".2f") -> str:
    if x is None:
        return "–"
    if isinstance(x, (bool, int)):
        return str(x)
    return format(float(x), fmt)


def check_run(run: Path) -> dict[str, Any]:
    """The run's summary, after checking that everything the report reads is on disk.

    Raises :class:`~cerebellum_lab.analysis.paper_figures.PaperRunError` naming the folder."""
    summary = pf.paper_summary(run)
    if summary.get("experiment") not in pf.FIGURES:
        raise pf.PaperRunError(f"{run}: unknown paper experiment {summary.get('experiment')!r}")
    phases = list(REQUIRED_PHASES) + [c for c in ("untrained_cb", "trained_cb") if summary.get(c)]
    for phase in phases:
        for name in (SUMMARY, LOG):
            if not (run / phase / name).is_file():
                raise pf.PaperRunError(f"{run}: missing {phase}/{name}")
    if summary.get("dcn_rasters"):
        try:
            rasters = inside(run, summary["dcn_rasters"], "summary.json dcn_rasters")
        except FileFormatError as error:
            raise pf.PaperRunError(str(error)) from None
        if not rasters.is_file():
            raise pf.PaperRunError(f"{run}: missing {summary['dcn_rasters']}")
    for key in ("without_cb", "with_cb", "reduction"):
        if not isinstance(summary.get(key), dict):
            raise pf.PaperRunError(f"{run}: {SUMMARY} has no {key!r} table (an unfinished or older run?)")
    return summary


# --- the tables ------------------------------------------------------------------------------------------


def _reaching_comparison(summary: dict[str, Any]) -> list[Row]:
    """Ours vs the paper for random and radial reaching (reductions in %, positive = smaller with the CB)."""
    r, p = summary["reduction"], summary.get("paper") or {}
    rel_without = r.get("reach_time_reduction_pct")
    rel_with = r.get("reach_time_reduction_relative_to_with_cb_pct")
    paper_t = p.get("reach_time_reduction_pct")
    closer = None
    if None not in (rel_without, rel_with, paper_t):
        d_with, d_without = abs(rel_with - paper_t), abs(rel_without - paper_t)
        closer = "with CB" if d_with < d_without else "without CB" if d_without < d_with else "with or without (equal)"
    if summary["experiment"] == "radial":
        convention = ("the paper's 120 % reduction cannot be a fraction of the time without the CB (that "
                      "would be a negative time), so its apparent convention is (t_without − t_with) / t_with, "
                      "the row above; "
                      f"for this run our number closer to the paper's is the one relative to the time {closer}")
    else:
        convention = ("the paper's 75 % reduction is possible under either convention; the radial figure suggests "
                      "(t_without − t_with) / t_with; for this run our number closer to the paper's is the one "
                      f"relative to the time {closer}")
    return [
        {"quantity": "max deviation reduction (mean ± sd over reaches)", "unit": "%",
         "measured": r.get("max_deviation_reduction_pct"), "measured_sd": r.get("max_deviation_reduction_sd_pct"),
         "paper": p.get("max_deviation_reduction_pct"), "paper_sd": p.get("max_deviation_reduction_sd_pct"),
         "source": "reduction.max_deviation_reduction_pct", "note": f"{r.get('paired_reaches')} paired reaches"},
        {"quantity": "reaching time reduction, relative to the time without CB", "unit": "%",
         "measured": rel_without, "measured_sd": None, "paper": paper_t, "paper_sd": None,
         "source": "reduction.reach_time_reduction_pct", "note": "(t_without − t_with) / t_without"},
        {"quantity": "reaching time reduction, relative to the time with CB", "unit": "%",
         "measured": rel_with, "measured_sd": None, "paper": paper_t, "paper_sd": None,
         "source": "reduction.reach_time_reduction_relative_to_with_cb_pct",
         "note": "(t_without − t_with) / t_with"},
        {"quantity": "reaching time: convention", "unit": "", "measured": None, "measured_sd": None, "paper": None,
         "paper_sd": None, "source": None, "note": convention, "closer_convention": closer},
        *_learning_rows(summary),
    ]


def _learning_rows(summary: dict[str, Any]) -> list[Row]:
    """The headline: what the cerebellum's learning does, trained_cb against untrained_cb on the same
    held-out targets: the reduction 100 (1 − trained / untrained), positive = better after learning."""
    effect = summary.get("learning_effect") or {}
    if not effect:
        return []
    key, label = (("max_error_ratio", "max contour error") if is_contour(summary)
                  else ("mean_max_deviation_ratio", "mean max deviation"))
    ratio = effect.get(key)
    held = ", ".join(f"{k}={v}" for k, v in (summary.get("held_out") or {}).items())
    return [{"quantity": f"learning effect: {label} reduction, trained vs untrained CB (held-out)", "unit": "%",
             "measured": None if ratio is None else 100.0 * (1.0 - ratio), "measured_sd": None,
             "paper": None, "paper_sd": None, "source": f"learning_effect.{key}",
             "note": f"both frozen, on held-out targets ({held}); the paper has no such control"}]


def _contour_comparison(summary: dict[str, Any]) -> list[Row]:
    """Ours vs the paper for the ∞ contour: before → after pairs, and the reduction (the paper prints none in %)."""
    w, c, r, p = summary["without_cb"], summary["with_cb"], summary["reduction"], summary.get("paper") or {}
    paper_err = p.get("max_error_mm") or [None, None]
    paper_time = p.get("completion_time_s") or [None, None]

    def reduction(pair: Sequence[float | None]) -> float | None:
        return None if None in pair or not pair[0] else 100.0 * (pair[0] - pair[1]) / pair[0]

    return [
        {"quantity": "max contour error (filtered), without → with CB", "unit": "mm",
         "measured": [w.get("max_error_mm"), c.get("max_error_mm")], "paper": list(paper_err),
         "measured_reduction_pct": r.get("max_error_reduction_pct"), "paper_reduction_pct": reduction(paper_err),
         "source": "without_cb.max_error_mm, with_cb.max_error_mm", "note": "paper: 'approximately 8 mm to 2.5 mm'"},
        {"quantity": "contour completion time, without → with CB", "unit": "s",
         "measured": [w.get("completion_time_s"), c.get("completion_time_s")], "paper": list(paper_time),
         "measured_reduction_pct": r.get("completion_time_reduction_pct"),
         "paper_reduction_pct": reduction(paper_time),
         "source": "without_cb.completion_time_s, with_cb.completion_time_s",
         "note": "paper: 'approximately 46 s to 33 s'"},
        {"quantity": "skipped contour points, without → with CB", "unit": "points",
         "measured": [w.get("skipped_points"), c.get("skipped_points")], "paper": None,
         "measured_reduction_pct": None, "paper_reduction_pct": None,
         "source": "without_cb.skipped_points, with_cb.skipped_points",
         "note": "not reported in the paper (a point is skipped after 1 s without reaching it)"},
        *_learning_rows(summary),
    ]


def run_report(run: Path, summary: dict[str, Any], figures: list[Path], out: Path) -> dict[str, Any]:
    """One run's entry of report.json."""
    comparison = _contour_comparison(summary) if is_contour(summary) else _reaching_comparison(summary)
    snapshots = {str(s["rounds_with_cb"]): s for s in (summary.get("snapshots") or {}).get("repetitions", [])}
    cycles = summary.get("e_pred_per_cycle") or []
    return {
        "run_dir": str(run),
        "experiment": summary["experiment"],
        "task": summary["task"],
        "seed": summary.get("seed"),
        # runs from before the better map knew only the paper's DM (network differential_map)
        "dm_network": summary.get("dm_network", PAPER_DM_NETWORK),
        "lesion": summary.get("lesion", "none"),
        "camera_delay": summary.get("camera_delay"),
        "wall_time_s": summary.get("wall_time_s"),
        "phases": summary.get("phases") or {},
        "comparison": comparison,
        "absolute": {k: summary.get(k) for k in CONDITIONS},
        "learning_effect": summary.get("learning_effect"),
        "held_out": summary.get("held_out"),
        "forward_model": summary.get("forward_model"),
        "parallel_fibres": summary.get("parallel_fibres"),
        "snapshots": snapshots,
        "e_pred_first_last_mm_s": ([cycles[0]["e_pred_norm_mm_s"], cycles[-1]["e_pred_norm_mm_s"]] if cycles else None),
        "n_cycles": len(cycles),
        "figures": [str(f.relative_to(out)) for f in figures],
    }


# --- markdown -------------------------------------------------------------------------------------------


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def folder_label(run_dir: str | Path, experiment: str) -> str:
    """A run's row label: its experiment and the folder name that tells it from other runs.

    ``cerebellum-lab-paper`` names each experiment's folder after the experiment
    (``runs/paper/<time>/radial``, ``…/<time>/seed_3/radial``), so that name says nothing new
    ("radial (radial)"): the label takes the first folder above it that does, giving
    ``radial (2026-12-16_08-48-24)``, ``radial (seed_3)``, and for a single experiment's run
    (``runs/radial/dm_cb/<time>``) ``radial (<time>)``."""
    parts = Path(run_dir).absolute().parts  # a relative folder still has the names above it
    while len(parts) > 1 and parts[-1] == experiment:
        parts = parts[:-1]
    return f"{experiment} ({parts[-1] if parts else run_dir})"


def run_label(entry: dict[str, Any]) -> str:
    """The row label of a report entry (:func:`folder_label` of its run folder)."""
    return folder_label(entry["run_dir"], entry["experiment"])


def comparison_cells(entry: dict[str, Any]) -> list[list[str]]:
    """[quantity, ours, paper, note] per comparison row, formatted (also the printed summary table)."""
    cells = []
    for row in entry["comparison"]:
        if row["unit"] == "%":
            ours, paper = _pct(row["measured"], row["measured_sd"]), _pct(row["paper"], row["paper_sd"])
            if entry["experiment"] == "radial" and "time" in row["quantity"] and row["paper"] is not None:
                paper += f" (printed as {_pct(-row['paper'])})"  # the paper's own sign: a change
        elif row["unit"] in ("mm", "s", "points"):
            m, p = row["measured"], row["paper"]
            ours = f"{_num(m[0], '.1f')} → {_num(m[1], '.1f')}"
            if row.get("measured_reduction_pct") is not None:
                ours += f" ({_pct(row['measured_reduction_pct'])} reduction)"
            paper = ("–" if p is None else
                     f"{_num(p[0], 'g')} → {_num(p[1], 'g')} ({_pct(row['paper_reduction_pct'])} reduction)")
        else:
            ours, paper = "", ""
        cells.append([row["quantity"] + (f" [{row['unit']}]" if row["unit"] not in ("", "%") else ""), ours, paper,
                      row["note"]])
    return cells


def _absolute_rows(entry: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    a = entry["absolute"]
    conditions = [k for k in CONDITIONS if a.get(k)]
    header = ["metric", *[CONDITION_LABELS[k] for k in conditions]]
    if is_contour(entry):
        keys = [("max_error_mm", "max error, filtered [mm]"), ("max_error_raw_mm", "max error, raw [mm]"),
                ("mean_error_mm", "mean error [mm]"), ("completion_time_s", "completion time [s]"),
                ("skipped_points", "skipped points")]
        rows = [[label, *[_num(a[c].get(k)) for c in conditions]] for k, label in keys]
    else:
        rows = [
            ["reaches", *[_num(a[c].get("n_reaches")) for c in conditions]],
            ["max deviation, mean ± sd [mm]",
             *[f"{_num(a[c].get('mean_max_deviation_mm'))} ± {_num(a[c].get('std_max_deviation_mm'))}"
               for c in conditions]],
            ["reaching time, mean ± sd [s]",
             *[f"{_num(a[c].get('mean_reach_time_s'))} ± {_num(a[c].get('std_reach_time_s'))}" for c in conditions]],
            ["success rate", *[_num(a[c].get("success_rate")) for c in conditions]],
        ]
    return header, rows


#: The paper's DM network (configs/network/differential_map.yaml); any other is another map (paper_dm=best).
PAPER_DM_NETWORK = "differential_map"


def dm_label(network: str) -> str:
    """A DM column's name: the paper's DM, or the other map by its network's name."""
    return "paper's DM" if network == PAPER_DM_NETWORK else f"DM {network}"


def dm_comparison(entries: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]] | None:
    """The same experiments (and seed, camera delay, lesion) run with two or more DMs side by side: one
    column of our numbers per DM, then the paper's; None when the report has one DM only. Two runs of one
    DM under the same key differ in something else (speed, preset): that experiment is left out, not
    paired by guess.

    This is the paper's remark put to the test: its DM "does not hold much improvement at the correct
    sensory values" — does the cerebellum still reduce deviation and time when the map is right?"""
    networks = sorted({e["dm_network"] for e in entries}, key=lambda n: (n != PAPER_DM_NETWORK, n))
    if len(networks) < 2:
        return None
    by_key: dict[tuple, dict[str, list[dict[str, Any]]]] = {}
    for e in entries:
        key = (e["experiment"], e["seed"], e["camera_delay"], e.get("lesion", "none"))
        by_key.setdefault(key, {}).setdefault(e["dm_network"], []).append(e)
    rows = []
    for (experiment, seed, delay, lesion), listed in by_key.items():
        # two runs of one DM here differ in something the key does not name: not paired by guess
        if len(listed) < 2 or any(len(runs) > 1 for runs in listed.values()):
            continue
        runs = {network: runs[0] for network, runs in listed.items()}
        cells = {network: {c[0]: c for c in comparison_cells(entry)} for network, entry in runs.items()}
        quantities = list(dict.fromkeys(q for network in networks if network in cells for q in cells[network]))
        for quantity in quantities:
            ours = [cells.get(n, {}).get(quantity, [quantity, "–", "", ""])[1] or "–" for n in networks]
            paper = next((cells[n][quantity][2] for n in networks if quantity in cells.get(n, {})), "")
            if any(v != "–" for v in ours) or paper:
                lesioned = "" if lesion == "none" else f", lesion {lesion}"
                rows.append([f"{experiment} (seed {seed}, D = {delay}{lesioned})", quantity, *ours, paper or "–"])
    if not rows:
        return None
    return ["experiment", "quantity", *[f"ours, {dm_label(n)}" for n in networks], "paper"], rows


def render_markdown(entries: list[dict[str, Any]], created: str) -> str:
    """report.md: an overview table over all runs, then one section per run."""
    lines = [f"# Paper report ({created})", "",
             "Reductions are with the cerebellum relative to the DM alone, 100 (without − with) / without: "
             "positive = smaller with the CB, as in summary.json (the paper prints a reduction of 31 % as "
             "−31 %).", "", "## Overview", ""]
    overview = [[run_label(e), *c[:3]]
                for e in entries for c in comparison_cells(e) if c[1] or c[2]]
    lines += _md_table(["run", "quantity", "ours", "paper"], overview)
    both = dm_comparison(entries)
    if both is not None:
        lines += ["", "## The paper's DM and the better map", "",
                  "The same experiments with each DM (`cerebellum-lab-paper` and `cerebellum-lab-paper "
                  "paper_dm=best`): does the cerebellum still add when the map is right?", ""]
        lines += _md_table(*both)
    for e in entries:
        lines += ["", f"## {e['experiment']} — `{e['run_dir']}`", "",
                  f"Seed {e['seed']}, camera delay {e['camera_delay']} control periods, wall time "
                  f"{_num(e['wall_time_s'], '.1f')} s.", "", "### Compared with the paper", ""]
        lines += _md_table(["quantity", "ours", "paper", "note"], comparison_cells(e))
        header, rows = _absolute_rows(e)
        lines += ["", "### Absolute numbers", ""] + _md_table(header, rows)
        probe = e.get("forward_model") or {}
        if probe:
            lines += ["", "### Is the cerebellum a forward model? (held-out probe)", "",
                      f"{probe.get('n_questions')} held-out commands (states over the task's workspace, all "
                      "directions, the DM's command perturbed): the prediction against the true motion "
                      "J(θ)·θ̇ (least-squares slope and R² per axis; the goal is R² ≥ 0.85, slope in "
                      "[0.8, 1.25]), and the trivial predictor ẋ = ẋ_ref.", ""]
            lines += _md_table(["predictor", "slope x", "slope y", "R² x", "R² y", "rmse x, y [mm/s]"], [
                [name, *[_num(v) for v in probe[name]["slope"]], *[_num(v) for v in probe[name]["r2"]],
                 ", ".join(_num(v) for v in probe[name]["rmse_mm_s"])]
                for name in ("untrained", "trained", "reference_only") if name in probe])
        fibres = e.get("parallel_fibres") or {}
        if fibres.get("trained"):
            t = fibres["trained"]
            lines += ["", f"Parallel fibres after training: {100 * t['dead_fraction']:.1f} % dead (weight 0), "
                      f"{100 * t['saturated_fraction']:.1f} % at the upper bound, mean weight "
                      f"{t['mean_weight']:.2f}."]
        if e["snapshots"]:
            lines += ["", "### Radial snapshots (the paper's Fig. 6: 0, 4, 8 repetitions)", ""]
            lines += _md_table(
                ["rounds with CB", "source", "max deviation, mean ± sd [mm]", "reaching time [s]", "success rate"],
                [[k, s.get("source", ""), f"{_num(s.get('mean_max_deviation_mm'))} ± "
                  f"{_num(s.get('std_max_deviation_mm'))}", _num(s.get("mean_reach_time_s")),
                  _num(s.get("success_rate"))] for k, s in sorted(e["snapshots"].items(), key=lambda kv: int(kv[0]))])
        if e["e_pred_first_last_mm_s"]:
            first, last = e["e_pred_first_last_mm_s"]
            lines += ["", f"|e_pred| over {e['n_cycles']} training cycles: {first:.2f} → {last:.2f} mm/s "
                      "(norm of the mean |e_pred| in x and y, first and last cycle)."]
        lines += ["", "### Wall time per phase", ""]
        lines += _md_table(["phase", "wall [s]", "iterations"],
                           [[k, _num(v.get("wall_s"), ".1f"), _num(v.get("iterations"))]
                            for k, v in e["phases"].items()] + [["total", _num(e["wall_time_s"], ".1f"), ""]])
        lines += ["", "### Figures", ""]
        lines += [f"![{Path(f).stem}]({f})" for f in e["figures"]]
    return "\n".join(lines) + "\n"


def render_text(entries: list[dict[str, Any]]) -> str:
    """The overview as plain text (what the command prints)."""
    rows = [[run_label(e), *c[:3]]
            for e in entries for c in comparison_cells(e) if c[1] or c[2]]
    text = _text_table(["run", "quantity", "ours", "paper"], rows)
    both = dm_comparison(entries)
    return text if both is None else text + "\n\nThe paper's DM and the better map:\n" + _text_table(*both)


def _text_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join([fmt.format(*header), fmt.format(*("-" * w for w in widths)), *(fmt.format(*r) for r in rows)])


def comparison_table(run_dirs: Sequence[str | Path]) -> str:
    """The printed overview for some run folders, without writing anything (for notebooks)."""
    entries = []
    for run in map(Path, run_dirs):
        entries.append(run_report(run, check_run(run), [], run))
    return render_text(entries)


# --- command ---------------------------------------------------------------------------------------------


def figure_folder(out: Path, summary: dict[str, Any], run: Path, taken: set[str]) -> Path:
    name = f"{summary['experiment']}_{run.resolve().name}"
    base, n = name, 1
    while name in taken:
        n += 1
        name = f"{base}_{n}"
    taken.add(name)
    return out / name
