"""The four-condition table of a set of paper run folders (not a test): markdown on stdout.

Groups the given folders (``cerebellum-lab experiment=paper/<name> … hydra.run.dir=DIR``, one per seed) by the
config keys named with ``--by`` (dotted, read from each folder's resolved ``config.yaml``), and prints
``analysis.aggregate.study_table`` over them: every condition's metric, mean [95 % CI] over the seeds, and
trained / untrained. It is what ``cerebellum-lab-aggregate`` prints for a ``-m`` sweep, for runs that were not
one sweep (e.g. each seed's speedj run loading that seed's ideal-servo DM checkpoint).

Run from the repository root: ``python benchmarks/paper_runs_table.py RUN_DIR [RUN_DIR ...] --by robot.servo.kind``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import common  # noqa: F401  (the repository on sys.path)
import yaml

from cerebellum_lab.analysis.aggregate import aggregate, study_table


def _get(config: dict[str, Any], dotted: str) -> str:
    node: Any = config
    for part in dotted.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return str(node)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--by", nargs="+", default=["robot.servo.kind"], help="config keys that group the runs")
    args = parser.parse_args()
    records = []
    for folder in args.runs:
        config = yaml.safe_load((folder / "config.yaml").read_text())
        overrides = {key: _get(config, key) for key in args.by}
        overrides["seed"] = str(config["seed"])
        records.append((overrides, json.loads((folder / "summary.json").read_text())))
    print(study_table(aggregate(records), args.by[0]))


if __name__ == "__main__":
    main()
