"""How many threads each network's engine runs on (``engine.threads`` of every command).

The kernels compiled for threads give the same spikes and weights on any count, so the choice is one of speed only.
Measured on this project's 2-core machine, idle (``benchmarks/scale.py``, dm_cb's cerebellum with STDP,
the time of 2 threads over that of 1):

* the paper's 1200-neuron cerebellum runs slower on 2 threads (1.34×): the threads meet several times
  per 1-ms step, and that costs more than the step's work; at 2200 neurons they break even (0.98×);
* from a few thousand neurons on, 2 threads win: 0.76× at 4200 neurons, 0.63× at 10 200, 0.71× at
  100 200, 0.63× at 300 200;
* a thread that shares its core with another busy process makes every step wait for the scheduler
  (30× slower on 2 threads with the other core busy), so jobs that run side by side (a sweep's
  workers, the paper suite's parallel experiments) must each run on 1 thread.

Hence ``auto``: every core this process may use (``cores``: all of them for one run, 1 for a job that
shares the machine) for networks of at least ``auto_min_neurons`` neurons, 1 thread below. A number
is used as given, for every network.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["AUTO", "ThreadPolicy"]

#: ``engine.threads`` that lets each network's size decide
AUTO = "auto"


@dataclass(frozen=True)
class ThreadPolicy:
    """``threads``: a fixed count, or None for ``auto``; ``cores``: the most ``auto`` may use."""

    threads: int | None = 1
    cores: int = 1
    auto_min_neurons: int = 4_000

    def for_network(self, n_neurons: int) -> int:
        """The thread count of a network of ``n_neurons`` neurons."""
        if self.threads is not None:
            return self.threads
        return self.cores if n_neurons >= self.auto_min_neurons else 1

    def describe(self) -> str:
        """``auto (2 cores, from 4000 neurons)`` or ``2``: the setting as a summary records it."""
        if self.threads is not None:
            return str(self.threads)
        return f"auto ({self.cores} cores, from {self.auto_min_neurons} neurons)"
