"""The joint accelerations a run's log holds (not a test): one JSON line per run folder and condition.

For each run folder given (a paper experiment's, with its conditions' ``log.mcap``, or a single run's), the
largest |Δθ̇|/Δt over the logged control periods (``/joint_states``), per joint and for the leading axis, leaving
out the periods that end in a placement (a goal's start with ``return_mode: reposition``: the arm is put back
at rest between reaches, as a ``movej`` between trials would, not servoed), and the share of periods at the
servo's limit. Under ``robot/servo=speedj`` none exceeds ``robot.servo.acceleration``.

Run from the repository root: ``python benchmarks/joint_acceleration.py RUN_DIR [RUN_DIR ...]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml
from common import emit

from cerebellum_lab.recording.mcap_reader import read_run

CONDITIONS = ("without_cb", "with_cb", "untrained_cb", "trained_cb", "without_cb_held_out")


def servoed_accelerations(log: Path) -> tuple[np.ndarray, int]:
    """|Δθ̇|/Δt per logged period and joint, less the periods ending in a placement, and their count."""
    run = read_run(log, ["/joint_states", "/events"])
    events = run.get("/events", {"t": np.zeros(0), "text": np.zeros(0, dtype=str)})
    starts = np.array([t for t, text in zip(events["t"], events["text"], strict=True) if " start" in str(text)])
    t, v = run["/joint_states"]["t"], run["/joint_states"]["velocity"]
    a = np.abs(np.diff(v, axis=0)) / np.diff(t)[:, None]
    placed = np.isin(np.round(t[1:], 6), np.round(starts, 6))
    return a[~placed], int(placed.sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    args = parser.parse_args()
    for folder in args.runs:
        servo = (yaml.safe_load((folder / "config.yaml").read_text()).get("robot") or {}).get("servo") or {}
        logs = {c: folder / c / "log.mcap" for c in CONDITIONS if (folder / c / "log.mcap").is_file()}
        if (folder / "log.mcap").is_file():
            logs = {"run": folder / "log.mcap"}
        for condition, log in logs.items():
            a, placed = servoed_accelerations(log)
            lead = a.max(axis=1)
            limit = servo.get("acceleration")
            at_limit = None if limit is None else round(100 * float(np.mean(lead >= limit - 1e-9)), 2)
            emit({"figure": "joint_acceleration", "run": str(folder), "condition": condition,
                  "servo": servo.get("kind", "ideal"), "limit_rad_s2": limit, "max_rad_s2": round(float(lead.max()), 4),
                  "max_per_joint_rad_s2": np.round(a.max(axis=0), 4).tolist(),
                  "p99_rad_s2": round(float(np.percentile(lead, 99)), 4), "periods_at_limit_pct": at_limit,
                  "periods": int(len(a)), "placements_left_out": placed})


if __name__ == "__main__":
    main()
