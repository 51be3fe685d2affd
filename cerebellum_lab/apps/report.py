"""``cerebellum-lab-report RUN_DIR [RUN_DIR …] [--out DIR]``: the report of paper runs
(:mod:`cerebellum_lab.analysis.report`).

Each run folder is checked before anything is written (``report.check_run``); a refused report leaves nothing
behind. Writes ``report.json``, ``report.md`` and the figures, and prints the table.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from cerebellum_lab.analysis import paper_figures as pf
from cerebellum_lab.analysis import report as _report  # its docstring is the command's description
from cerebellum_lab.analysis.report import check_run, figure_folder, render_markdown, render_text, run_report
from cerebellum_lab.errors import BadInputError
from cerebellum_lab.runtime.run_folder import check_output_folder
from cerebellum_lab.storage.run_dir import write_text_atomic

DESCRIPTION = (_report.__doc__ or "").split("\n")[0]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``cerebellum-lab-report``; returns the exit code (0, or 2 for a bad folder)."""
    from cerebellum_lab.guards.one_line import bad_input_exits

    with bad_input_exits("cerebellum-lab-report"):  # a path the file system cannot hold: one line too
        return _main(argv)


def _main(argv: Sequence[str] | None) -> int:
    from cerebellum_lab.guards.arguments import OneLineArgumentParser

    parser = OneLineArgumentParser(prog="cerebellum-lab-report", description=DESCRIPTION)
    parser.add_argument("run_dirs", nargs="+", type=Path, metavar="RUN_DIR", help="paper run folders")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default: runs/report/<time>/ under the working folder, as every "
                             "command's output)")
    args = parser.parse_args(argv)
    runs: list[tuple[Path, dict[str, Any]]] = []
    for run in args.run_dirs:
        try:
            runs.append((run, check_run(run)))
        except pf.PaperRunError as exc:
            print(f"cerebellum-lab-report: error: {exc}", file=sys.stderr)
            return 2
    created = time.strftime("%Y-%m-%d %H:%M:%S")
    # microseconds in the name (datetime's %f; time.strftime has none), so two reports in one second do not share it
    out: Path = args.out or Path("runs") / "report" / datetime.now().strftime("%Y-%m-%d_%H-%M-%S-%f")
    for run, _ in runs:
        resolved_run, resolved_out = run.resolve(), out.resolve()
        if resolved_out == resolved_run or resolved_run in resolved_out.parents:
            print(f"cerebellum-lab-report: error: --out={out}: lies inside the run folder {run}; a report never "
                  "writes into its runs", file=sys.stderr)
            return 2
    missing = [p for p in (out.absolute(), *out.absolute().parents) if not p.exists()]
    made = missing[-1] if missing else None  # the topmost folder this report creates (removed if refused)
    existing = {p.name for p in out.iterdir()} if out.is_dir() else set()
    try:
        out = check_output_folder(out, "--out")
    except BadInputError as exc:
        print(f"cerebellum-lab-report: error: {exc}", file=sys.stderr)
        return 2
    entries, taken = [], set()
    for run, summary in runs:
        try:
            figures = pf.draw_all(run, figure_folder(out, summary, run, taken))
            entries.append(run_report(run, summary, figures, out))
        except (pf.PaperRunError, BadInputError, KeyError, TypeError, ValueError, AttributeError, IndexError,
                RecursionError) as exc:  # a log or summary that is not what a paper run writes
            text = str(exc) if isinstance(exc, BadInputError) else (
                f"{run}: a summary.json or log holds what no paper run writes ({type(exc).__name__}: "
                f"{str(exc).splitlines()[0][:160] if str(exc) else ''})")
            print(f"cerebellum-lab-report: error: {text}", file=sys.stderr)
            if made is not None:  # a refused report leaves nothing behind
                shutil.rmtree(made, ignore_errors=True)
            else:
                for entry in list(out.iterdir()):
                    if entry.name not in existing:
                        shutil.rmtree(entry, ignore_errors=True) if entry.is_dir() else entry.unlink()
            return 2
    write_text_atomic(out / "report.json", json.dumps({"created": created, "runs": entries}, indent=2) + "\n")
    write_text_atomic(out / "report.md", render_markdown(entries, created))
    print(render_text(entries))
    print(f"Report folder: {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
