"""This engine against NEST through PyNN (issue 28; not a test): one JSON line per population with both engines'
rates under the same input spike trains, then one per Izhikevich firing pattern.

The network runs open loop on this engine with the network job's stimulus (``cerebellum-lab-network``: the MF by
their receptive fields, the IO forced; plasticity off), then its exported PyNN script
(``cerebellum_lab/interop/pynn_script.py``) runs on pyNN.nest with the driven populations replaced by the spike
trains this engine gave them (``cerebellum_lab/jobs/nest_crosscheck.py``). ``agree`` applies the issue's test:
within 10 % of the larger rate, or 2 Hz where rates are low. Needs the extra: ``pip install -e '.[nest]'``.

Run from the repository root: ``python benchmarks/nest_crosscheck.py [--network cerebellum] [--seconds 4]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from common import emit, environment

from cerebellum_lab.jobs.nest_crosscheck import firing_patterns, nest_available, open_loop, rates_agree


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--network", default="cerebellum", help="a network of configs/network/ (cerebellum, "
                                                                "differential_map, …)")
    parser.add_argument("--seconds", type=float, default=4.0, help="network seconds of the open-loop run")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    problem = nest_available()
    if problem is not None:
        sys.exit(f"nest_crosscheck: {problem}")
    emit({"figure": "environment", **environment()})
    with tempfile.TemporaryDirectory() as folder:
        for record in open_loop(args.network, args.seconds, args.seed, Path(folder)):
            emit({"figure": "nest_crosscheck", "network": args.network, "seconds": args.seconds, **record,
                  "agree": True if record["input"] else rates_agree(record)})
    for record in firing_patterns():
        emit({"figure": "izhikevich_pattern", **record})


if __name__ == "__main__":
    main()
