"""The cerebellum's offline learning curves, from ``cerebellum_probe.py`` outputs (JSON lines), in one figure.

    python benchmarks/cerebellum_curve.py A.jsonl [B.jsonl ...] [--labels a b ...] --out curve.png

Per file, the held-out probe's R² per axis against the teaching iterations, and, where the file holds a
``--stages`` line, the best linear readout of the granule cells (dashed): the limit of what any output
layer could read from that granular layer.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def read(path: Path) -> tuple[list[dict], dict | None]:
    probes, stages = [], None
    for line in path.read_text().splitlines():
        if not line.startswith("{"):
            continue
        record = json.loads(line)
        if record.get("figure") == "probe":
            probes.append(record)
        elif record.get("figure") == "stages":
            stages = record
    return probes, stages


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", type=Path)
    parser.add_argument("--labels", nargs="*")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    labels = args.labels or [f.stem for f in args.files]
    if len(labels) != len(args.files):
        print(f"--labels: {len(labels)} labels for {len(args.files)} files", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (path, label) in enumerate(zip(args.files, labels, strict=True)):
        probes, stages = read(path)
        iterations = [p["iterations"] for p in probes]
        for axis, ax in enumerate(axes):
            ax.plot(iterations, [p["r2"][axis] for p in probes], "o-", color=colours[k % len(colours)], label=label)
            if stages:
                ax.axhline(stages["gc_linear_readout_r2"][axis], ls="--", color=colours[k % len(colours)], lw=1)
    for axis, ax in enumerate(axes):
        ax.set_title(f"held-out probe, {'xy'[axis]} (dashed: GC linear readout)")
        ax.set_xlabel("teaching iterations")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("R²")
    axes[0].set_ylim(0, 1)
    axes[0].legend(loc="lower right")
    figure.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=120)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
