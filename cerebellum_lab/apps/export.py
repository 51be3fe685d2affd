"""``cerebellum-lab-export RUN_DIR [--format nwb] [--out FILE] [--populations P] [--set export.KEY=VALUE]``:
a run's spikes, weights and behaviour as an NWB file.

Reads one run folder (``config.yaml``, ``summary.json``, ``log.mcap``; a phase folder of a paper
experiment is one), finds the saved weights of its networks (:mod:`cerebellum_lab.export.weights`) and
writes ``RUN_DIR/export.nwb`` (or ``--out``), then prints one line: what it wrote and which weights it
could not export. ``--populations`` chooses the units (:mod:`~.selection`), ``--set`` a metadata key for
this file (:mod:`cerebellum_lab.config.export_metadata`: the experimenter, the subject). Running it again
replaces the file: it is derived data. Everything is checked before anything is written; bad input is one
line on stderr and exit code 2, and leaves no file behind.

    cerebellum-lab-export runs/radial/dm_cb/2026-12-17_21-47-58-368251
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from cerebellum_lab.errors import ConfigError, FileFormatError
from cerebellum_lab.guards.arguments import OneLineArgumentParser
from cerebellum_lab.guards.one_line import bad_input_exits
from cerebellum_lab.runtime.interrupt import stop_now_on_signals

if TYPE_CHECKING:  # the writer imports pynwb: only when there is something to write
    from cerebellum_lab.config.export_metadata import ExportSettings
    from cerebellum_lab.export.nwb import ExportReport
    from cerebellum_lab.export.run_folder import RunFolder

PROG = "cerebellum-lab-export"
#: The formats written, by --format name (Neo users read the NWB file with neo.io.NWBIO).
FORMATS = ("nwb",)
DEFAULT_NAME = "export.nwb"


def _check_out(out: Path) -> None:
    """The output must be a new or regular ``.nwb`` file in an existing folder (never a run's own files)."""
    if out.suffix != ".nwb":
        raise ConfigError("--out", str(out), "must name a .nwb file (so that it can never replace a run's own "
                          "log.mcap, summary.json or config.yaml)")
    if out.is_symlink() or (out.exists() and not out.is_file()):
        raise ConfigError("--out", str(out), "exists and is not a regular file; name a new or a regular .nwb file")
    if not out.parent.is_dir():
        raise ConfigError("--out", str(out), f"its folder {out.parent} does not exist (it is not made)")
    probe = out.parent / f".{out.name}.probe-{os.getpid()}"  # made and removed: can the folder be written in?
    problem = None
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        problem = error.strerror
    if problem is not None:  # raised outside the handler, so that the one line is ours alone
        raise ConfigError("--out", str(out), f"its folder {out.parent} cannot be written in ({problem})")


def _settings(run: RunFolder, overrides: list[str]) -> ExportSettings:
    """The run's own ``export.*`` (a fault in them named in its config.yaml), then with ``--set`` put in."""
    from cerebellum_lab.config.export_metadata import export_settings, with_overrides

    problem = None
    try:
        export_settings(run.config.get("export"))
    except ConfigError as error:
        problem = str(error)
    if problem is not None:  # raised outside the handler, so that the one line is ours alone
        raise FileFormatError(run.path / "config.yaml", problem)
    return export_settings(with_overrides(run.config.get("export"), overrides))


def describe_export(report: ExportReport) -> str:
    """The command's one line: the file, its units and spikes, the projections, and what was left out."""
    recorded = f" ({', '.join(report.recorded)})" if report.recorded else ""
    parts = [f"{report.units} units{recorded}", f"{report.spikes} spikes", f"{report.projections} projections",
             f"{len(report.behavior)} behaviour series", f"{report.trials} trial{'' if report.trials == 1 else 's'}"]
    sources = [f"{w.network} weights from {w.source}" for w in report.weights if w.missing is None]
    missing = [f"{w.network} weights not exported: {w.missing}" for w in report.weights if w.missing is not None]
    return f"wrote {report.path}: " + ", ".join(parts) + "".join(f"; {s}" for s in sources + missing)


def main(argv: Sequence[str] | None = None) -> int:
    parser = OneLineArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="one run's folder (config.yaml, summary.json, "
                        "log.mcap)")
    parser.add_argument("--format", default="nwb", choices=FORMATS, help="the file format (default: nwb)")
    parser.add_argument("--out", type=Path, default=None, metavar="FILE",
                        help=f"where to write it (default: RUN_DIR/{DEFAULT_NAME})")
    parser.add_argument("--populations", default="outputs", metavar="P",
                        help="which recorded populations become units: outputs (default: the DM's output layer "
                             "and the DCN), all, or names with an optional fraction of their neurons, e.g. "
                             "DCN,GC:0.1")
    parser.add_argument("--set", action="append", default=[], metavar="export.KEY=VALUE", dest="overrides",
                        help="a metadata key for this file, e.g. --set 'export.experimenter=[\"Doe, Jane\"]' "
                             "(repeatable; the run's config.yaml gives the rest)")
    args = parser.parse_args(argv)
    with bad_input_exits(PROG), stop_now_on_signals("nothing was written (the file is written whole or not at all)"):
        from cerebellum_lab.config.export_metadata import export_settings, with_overrides
        from cerebellum_lab.export.run_folder import check_run_folder, read_run_folder
        from cerebellum_lab.export.selection import parse_populations, select_populations

        choice = parse_populations(args.populations)
        export_settings(with_overrides({}, args.overrides))  # --set's form and values, before the log is read
        check_run_folder(args.run_dir)  # the cheap checks first: a bad --out is refused before the log is read
        out = args.out if args.out is not None else args.run_dir / DEFAULT_NAME
        _check_out(out)
        run = read_run_folder(args.run_dir)
        settings = _settings(run, args.overrides)
        selected = select_populations(run, choice)
        from cerebellum_lab.export.nwb import write_nwb
        from cerebellum_lab.export.weights import find_weights

        report = write_nwb(run, find_weights(run), out, settings, selected)
    print(describe_export(report))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
