"""``cerebellum-lab``: run one experiment (or a Hydra sweep) from configs/ and leave a run folder.

    cerebellum-lab task=radial controller=jacobian robot.camera.delay=3 seed=1
    cerebellum-lab -m seed=0,1 hydra/launcher=joblib
    cerebellum-lab -m experiment=classical_table

Bad input ends with one line on stderr naming the key and what is allowed, and a non-zero exit:
unknown group choices are caught before Hydra starts (Hydra's own message lists its search path),
range errors (``ConfigError``) inside the job.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, TextIO

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from cerebellum_lab.control import load_plugins
from cerebellum_lab.experiments.runner import run_experiment
from cerebellum_lab.experiments.schema import register_schemas
from cerebellum_lab.experiments.summary import describe
from cerebellum_lab.experiments.validate import ConfigError

CONFIG_DIR = (Path(__file__).resolve().parent.parent / "configs").resolve()
CHECKED_GROUPS = ("task", "controller", "robot", "experiment")
PROG = "cerebellum-lab"

register_schemas()
load_plugins()


def group_options(group: str) -> list[str]:
    """The YAML entries of a config group (schemas in the ConfigStore are not user choices)."""
    d = CONFIG_DIR / group
    return sorted(p.stem for p in d.glob("*.yaml")) if d.is_dir() else []


def check_group_overrides(argv: list[str]) -> str | None:
    """The one-line error for an override that picks an unknown group entry, or None."""
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key.startswith("override "):
            key = key[len("override "):].strip()
        key = key.lstrip("/")
        if key not in CHECKED_GROUPS or "(" in value:
            continue
        options = group_options(key)
        for v in value.split(","):
            v = v.strip()
            if key == "experiment" and v in ("null", ""):
                continue
            if v not in options:
                return f"{PROG}: error: {key}={v}: unknown {key}; choose one of: {', '.join(options)}"
    return None


class _StderrGate:
    """Holds stderr back until the job starts, so Hydra's multi-line composition errors can be condensed.

    Hydra reports a bad override (misspelled key, wrong type) as several lines plus a HYDRA_FULL_ERROR hint.
    Until ``release()`` (the first line of the job) everything written to stderr is buffered; if the program
    then exits with an error, ``condense`` turns the buffer into one line.  Log handlers and progress bars
    that captured the gate keep working: after release it forwards every write.
    """

    def __init__(self, real: TextIO):
        self.real = real
        self.buffer: list[str] = []
        self.released = False

    def write(self, text: str) -> int:
        if self.released:
            return self.real.write(text)
        self.buffer.append(text)
        return len(text)

    def flush(self) -> None:
        if self.released:
            self.real.flush()

    def release(self) -> None:
        if not self.released:
            self.released = True
            self.real.write("".join(self.buffer))
            self.buffer.clear()
            self.real.flush()

    def condense(self) -> str:
        skip = ("Set the environment variable HYDRA_FULL_ERROR", "To append to your config", "object_type=",
                "reference_type=")
        lines = [ln.strip() for ln in "".join(self.buffer).splitlines()]
        kept = [ln.rstrip(".") for ln in lines if ln and not ln.startswith(skip)]
        return f"{PROG}: error: " + "; ".join(kept)[:400]

    def __getattr__(self, name: str) -> Any:
        return getattr(self.real, name)


_GATE: _StderrGate | None = None


@hydra.main(config_path=str(CONFIG_DIR), config_name="config", version_base="1.3")
def _app(cfg: DictConfig) -> Any:
    if isinstance(sys.stderr, _StderrGate):  # not referenced by name: the task function must stay picklable
        sys.stderr.release()
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        summary = run_experiment(cfg, run_dir)
    except ConfigError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        sys.exit(2)
    print(describe(summary), flush=True)
    keys = ("mean_max_deviation_mm", "mean_reach_time_s", "success_rate", "max_error_mm", "completion_time_s",
            "skipped_points")
    return {k: summary[k] for k in keys if k in summary}


def main() -> None:
    """Console-script entry point (``cerebellum_lab.cli:main``)."""
    err = check_group_overrides(sys.argv[1:])
    if err is not None:
        print(err, file=sys.stderr)
        sys.exit(2)
    if os.environ.get("HYDRA_FULL_ERROR") == "1":  # the user asked for Hydra's full report
        _app()
        return
    global _GATE
    real = sys.stderr
    _GATE = _StderrGate(real)
    sys.stderr = _GATE
    try:
        _app()
    except SystemExit as e:
        if e.code not in (0, None) and not _GATE.released and _GATE.buffer:
            sys.stderr = real
            print(_GATE.condense(), file=real)
            _GATE.buffer.clear()
            raise SystemExit(2) from None
        raise
    finally:
        _GATE.release()
        sys.stderr = real


if __name__ == "__main__":
    main()
