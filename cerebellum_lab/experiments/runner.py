"""One experiment from a composed config to a finished run folder.

Order matters for robustness: everything is validated and built *before* the first file is written,
so a bad config leaves nothing behind but Hydra's own ``.hydra/`` folder.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from cerebellum_lab.experiments import run_dir as rd
from cerebellum_lab.experiments.build import build_run
from cerebellum_lab.experiments.loop import run_loop
from cerebellum_lab.experiments.summary import build_summary


def _plain(cfg: Any) -> dict[str, Any]:
    if isinstance(cfg, DictConfig):
        return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]
    return dict(cfg)


def run_experiment(cfg: Any, run_dir: str | Path) -> dict[str, Any]:
    """Run the configured task with the configured controller; write config.yaml, log.mcap, summary.json.

    Raises ``ConfigError`` (before writing anything) when a value is out of range.
    """
    plain = _plain(cfg)
    out = Path(run_dir)
    setup = build_run(plain)
    out.mkdir(parents=True, exist_ok=True)
    rd.claim(out)
    rd.write_text_atomic(out / rd.CONFIG, OmegaConf.to_yaml(OmegaConf.create(plain)))
    recorder = None
    try:
        if plain.get("log_mcap", True):
            from cerebellum_lab.recording import McapRecorder

            meta = {"task": plain["task"]["name"], "controller": plain["controller"]["name"],
                    "seed": plain["seed"], "camera_delay": plain["robot"]["camera"]["delay"],
                    "control_period_s": plain["robot"]["control_period"], "plane": "x = x_world, y = z_world (m)"}
            recorder = McapRecorder(out / rd.LOG, flush_every_s=1.0, metadata=meta)
        result = run_loop(setup, recorder, progress=bool(plain.get("progress", False)))
    finally:
        if recorder is not None:
            recorder.close()
        setup.controller.close()
    summary = build_summary(plain, result, setup.plan.meta, setup.plan.contour_points, str(out))
    rd.write_summary(out, summary)
    if plain.get("figures", False):
        try:
            from cerebellum_lab.analysis.figures import plot_run
        except ImportError as e:  # the figure module is optional at this layer
            print(f"cerebellum-lab: figures skipped ({e})", file=sys.stderr)
        else:
            plot_run(out)
    return summary
