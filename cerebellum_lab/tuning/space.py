"""The Optuna sweeper's settings and search space, checked before anything runs.

The search space is written in Hydra's override grammar, in ``hydra.sweeper.params`` (an experiment
file) or on the command line after ``-m``, as Hydra's own Optuna sweeper reads it:

- ``interval(a, b)``: a float in [a, b]; ``tag(log, interval(a, b))`` on a log scale (a > 0). Hydra's
  grammar makes both ends of an interval floats, so an integer parameter takes ``range``;
- ``range(a, b[, step])``: the values Hydra's basic sweeper would run, b excluded (``range(1, 5)`` is
  1, 2, 3, 4); integers become an integer distribution, floats a float one with that step;
- ``choice(x, y, ...)`` or ``x,y,...`` (and ``glob(...)`` over a config group): one of the values;
- a plain value: fixed, passed to every job as it is. A key given twice takes the last one, so a value
  on the command line replaces the experiment file's range (``... controller.cb.coding.io_rate_hz=50``
  freezes it).

:func:`check_settings` refuses a bad ``hydra.sweeper.*`` value and :func:`search_space` a bad range,
each with a :class:`~cerebellum_lab.errors.ConfigError` naming the key; :meth:`SearchSpace.preflight_jobs`
gives the preflight the corners of a pairwise covering of the space (every pair of parameters at every
pair of their range ends and choices) and its centre, jobs it composes and checks like any other job.
Nothing here writes a file.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cerebellum_lab.errors import ConfigError

#: The sweeper's ``_target_``: the preflight checks its search space (hydra_plugins/cerebellum_lab_optuna_sweeper).
SWEEPER_TARGET = "hydra_plugins.cerebellum_lab_optuna_sweeper.optuna_sweeper.OptunaSweeper"
DIRECTIONS = ("minimize", "maximize")
#: What a sampler's ``_target_`` may name: these of Optuna's samplers, nothing else (a prefix would admit
#: anything importable below it), each with its entry of the group ``hydra/sweeper/sampler``.
SAMPLERS = {"optuna.samplers.TPESampler": "tpe", "optuna.samplers.RandomSampler": "random"}
#: The most corners the preflight checks (SearchSpace.preflight_points), a safety limit: k ranges need a
#: few more than k, but two choices of m and n values need m·n (two of 20 values: 400), and each corner
#: is a job that Hydra composes and checks in ~0.4 s. A larger covering is checked only this far (its
#: first corners).
MAX_CORNERS = 256
_NAME = re.compile(r"[A-Za-z0-9_.-]+")
_DOTTED = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


@dataclass(frozen=True)
class Settings:
    """``hydra.sweeper.*`` less the search space, checked."""

    direction: str
    objective: str | None
    study_name: str
    storage: str | None
    n_trials: int
    n_jobs: int
    max_wall_s: float | None
    sampler: dict[str, Any]
    average_over: dict[str, list[Any]] = field(default_factory=dict)
    preset_path: str | None = None
    preset_package: str = ""

    @property
    def sqlite_file(self) -> Path | None:
        """The SQLite file of ``storage`` (relative paths from the working directory), or None."""
        if self.storage is None or not self.storage.startswith("sqlite:///"):
            return None
        return Path(self.storage[len("sqlite:///"):]).expanduser()



def _check_storage_driver(key: str, storage: str) -> None:
    """The database driver of an Optuna storage URL must be importable here, or every trial fails in the sweep
    (``postgresql://…`` without psycopg2): SQLAlchemy names the driver it would load."""
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError, NoSuchModuleError

    try:
        make_url(storage).get_dialect().import_dbapi()
    except (ArgumentError, NoSuchModuleError, ValueError) as error:
        raise ConfigError(key, storage, f"is not a database URL SQLAlchemy knows ({error})") from None
    except ImportError as error:
        raise ConfigError(key, storage, f"needs the database driver {error.name or str(error)!r}, which is not "
                          "installed here (pip install it, or use sqlite:///<file>)") from None


def _integer(key: str, value: Any, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        raise ConfigError(key, value, f"must be an integer ≥ {low}" + (f" and ≤ {high}" if high is not None else ""))
    return value


#: The most trials one sweep adds (a study is resumed for more), and the most jobs in one batch (a cluster's
#: launcher runs a batch at once; more than this is a typo, not a cluster).
MAX_TRIALS = 100_000
MAX_BATCH = 10_000
#: The most jobs one trial averages over (the grid of ``average_over``): each is a whole run.
MAX_AVERAGE_POINTS = 1000
#: A range of at most this many values is expanded as Hydra expands it; a longer one (range(1, 1000000000))
#: is taken from its ends and step, without listing its values.
MAX_EXPANDED_RANGE = 100_000
#: The samplers' integer options and their least values (``n_startup_trials=-3`` would reach Optuna's sampler).
SAMPLER_COUNTS = {"n_startup_trials": 0, "n_ei_candidates": 1, "seed": 0}


def check_settings(node: Mapping[str, Any]) -> Settings:
    """The sweeper's settings (a plain, resolved ``hydra.sweeper``), or a ConfigError naming the key."""
    key = "hydra.sweeper"
    n_trials = _integer(f"{key}.n_trials", node.get("n_trials"), 1, MAX_TRIALS)
    n_jobs = _integer(f"{key}.n_jobs", node.get("n_jobs"), 1, MAX_BATCH)
    for option, low in SAMPLER_COUNTS.items():
        value = (node.get("sampler") or {}).get(option) if isinstance(node.get("sampler"), Mapping) else None
        if value is not None:
            _integer(f"{key}.sampler.{option}", value, low, 2**32 - 1 if option == "seed" else MAX_TRIALS)
    wall = node.get("max_wall_s")
    if wall is not None and (isinstance(wall, bool) or not isinstance(wall, (int, float)) or not math.isfinite(wall)
                             or wall <= 0):
        raise ConfigError(f"{key}.max_wall_s", wall, "must be a number of seconds > 0, or null (no limit)")
    direction = node.get("direction")
    if direction not in DIRECTIONS:
        raise ConfigError(f"{key}.direction", direction, f"choose one of {', '.join(DIRECTIONS)}")
    objective = node.get("objective")
    if objective is not None and not (isinstance(objective, str) and _DOTTED.fullmatch(objective)):
        raise ConfigError(f"{key}.objective", objective, "must be null (the job returns a number) or the key of "
                          "the returned mapping that holds it (dots for nested keys)")
    name = node.get("study_name")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ConfigError(f"{key}.study_name", name, "must be a plain name (letters, digits, _ . -)")
    storage = node.get("storage")
    if storage is not None:
        if not isinstance(storage, str) or "://" not in storage:
            raise ConfigError(f"{key}.storage", storage, "must be a database URL (sqlite:///path/to/study.db) or "
                              "null (in memory: nothing to resume)")
        if storage.startswith("sqlite:") and (not storage.startswith("sqlite:///") or
                                              not storage[len("sqlite:///"):].strip()):
            raise ConfigError(f"{key}.storage", storage, "an SQLite storage is sqlite:///<file> (relative to the "
                              "working directory) or sqlite:////<absolute file>")
        _check_storage_driver(f"{key}.storage", storage)
    sampler = node.get("sampler")
    target = sampler.get("_target_") if isinstance(sampler, Mapping) else None
    if not isinstance(target, str) or target not in SAMPLERS:
        raise ConfigError(f"{key}.sampler._target_", target, f"must be one of {', '.join(SAMPLERS)}: "
                          "hydra/sweeper/sampler=tpe or random")
    for option in sampler:  # one added with +hydra.sweeper.sampler.<option>=…: the sampler would fail mid-sweep
        if option != "_target_" and option not in sampler_options(target):
            raise sampler_option_refused(option, target, sampler[option])
    seed = sampler.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ConfigError(f"{key}.sampler.seed", seed, "must be an integer in [0, 2^32): the same seed gives the "
                          "same trials")
    average = node.get("average_over") or {}
    if not isinstance(average, Mapping):
        raise ConfigError(f"{key}.average_over", average, "must be a mapping of keys to lists of values, e.g. "
                          "{seed: [100, 101]}, or null")
    for name_, values in average.items():
        where = f"{key}.average_over.{name_}"
        if str(name_).startswith("hydra"):
            raise ConfigError(where, values, "a job's key, not one of Hydra's")
        if not isinstance(values, Sequence) or isinstance(values, str) or not values:
            raise ConfigError(where, values, "must be a non-empty list of values")
        if any(not isinstance(v, (str, int, float, bool)) for v in values) or len(set(map(str, values))) < len(values):
            raise ConfigError(where, values, "must be a list of distinct plain values (numbers, words)")
    points = math.prod(len(values) for values in average.values())
    if points > MAX_AVERAGE_POINTS or n_trials * points > MAX_TRIALS:
        raise ConfigError(f"{key}.average_over", {str(k): f"{len(v)} values" for k, v in average.items()},
                          f"a grid of {points} jobs per trial ({n_trials * points} jobs in all); at most "
                          f"{MAX_AVERAGE_POINTS} per trial and {MAX_TRIALS} in all")
    preset = node.get("preset") or {}
    path, package = preset.get("path"), preset.get("package") or ""
    if path is not None and (not isinstance(path, str) or not path.endswith(".yaml")):
        raise ConfigError(f"{key}.preset.path", path, "must be the path of a .yaml file (user://<group>/<name>.yaml "
                          "in the user's presets folder, pkg://<package>/<file> inside an installed package), or "
                          "null (no preset)")
    if not isinstance(package, str) or (package and not _DOTTED.fullmatch(package)):
        raise ConfigError(f"{key}.preset.package", package, "must be a dotted config key (controller.cb) or ''")
    return Settings(direction=direction, objective=objective, study_name=name, storage=storage, n_trials=n_trials,
                    n_jobs=n_jobs, max_wall_s=None if wall is None else float(wall), sampler=dict(sampler),
                    average_over={str(k): list(v) for k, v in average.items()}, preset_path=path,
                    preset_package=package)


def sampler_options(target: str) -> list[str]:
    """The keyword arguments the sampler ``target`` (a key of :data:`SAMPLERS`) takes, from its signature:
    what ``hydra.sweeper.sampler`` may hold besides ``_target_``."""
    import importlib
    import inspect

    module, _, name = target.rpartition(".")
    parameters = inspect.signature(getattr(importlib.import_module(module), name)).parameters.values()
    return [p.name for p in parameters if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]


_UNKNOWN = object()


def sampler_option_refused(option: str, target: str, value: Any = _UNKNOWN, where: str | None = None) -> ConfigError:
    """The refusal of ``hydra.sweeper.sampler.<option>`` for a sampler that lacks it: the sampler's options,
    and the other sampler that has it. ``value``: as given (unknown when a config file sets it, ``where``)."""
    key = f"hydra.sweeper.sampler.{option}"
    others = [f"{t.rpartition('.')[2]}'s (hydra/sweeper/sampler={choice})" for t, choice in SAMPLERS.items()
              if t != target and option in sampler_options(t)]
    allowed = (f"{target.rpartition('.')[2]} (hydra/sweeper/sampler={SAMPLERS[target]}) takes only "
               f"{', '.join(sampler_options(target))}" + (f"; {option} is {others[0]} option" if others else "")
               + (f" (set in {where})" if where else ""))
    return ConfigError(key, allowed) if value is _UNKNOWN else ConfigError(key, value, allowed)


def preset_file(path: str) -> Path:
    """``path`` on disk: ``user://<file>`` in the user's presets folder (:func:`cerebellum_lab.paths.user_presets_dir`,
    which the config search path holds, so ``user://controller/cb/tuned.yaml`` is ``controller/cb=tuned``),
    ``pkg://<package>/<file>`` inside an importable package's folder, else as given."""
    from cerebellum_lab.paths import USER_PRESETS_SCHEME, user_presets_dir

    if path.startswith(USER_PRESETS_SCHEME):
        rest = path[len(USER_PRESETS_SCHEME):]
        if not rest or Path(rest).is_absolute() or ".." in Path(rest).parts:
            raise ConfigError("hydra.sweeper.preset.path", path, "user://<group>/<name>.yaml, a file inside the "
                              f"user's presets folder {user_presets_dir()}")
        return user_presets_dir() / rest
    if not path.startswith("pkg://"):
        return Path(path).expanduser()
    import importlib.util

    package, _, rest = path[len("pkg://"):].partition("/")
    spec = importlib.util.find_spec(package) if package else None
    folders = list(spec.submodule_search_locations or []) if spec is not None else []
    if not folders or not rest:
        raise ConfigError("hydra.sweeper.preset.path", path, "pkg://<an importable package>/<file>.yaml")
    return Path(folders[0]) / rest


def _value_text(value: Any) -> str:
    """A value as the right-hand side of an override (floats exactly, as Python writes them)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return repr(value)
    return str(value)


@dataclass
class SearchSpace:
    """Optuna's distributions by override key, the fixed overrides, and the repeats a trial averages over."""

    distributions: dict[str, Any]
    fixed: list[str]
    repeats: list[list[str]]
    average_over: dict[str, list[Any]] = field(default_factory=dict)

    def job(self, params: Mapping[str, Any], repeat: Sequence[str] = ()) -> list[str]:
        """The overrides of one job: the fixed ones, the trial's values, one repeat's."""
        return [*self.fixed, *(f"{k}={_value_text(v)}" for k, v in params.items()), *repeat]

    def trial_jobs(self, params: Mapping[str, Any]) -> list[list[str]]:
        return [self.job(params, repeat) for repeat in self.repeats]

    def preflight_points(self) -> list[tuple[str, dict[str, Any]]]:
        """The points of the space the preflight checks, each ``(what, values)``: ``what`` is "corner" or
        "centre".

        The ends of the ranges alone are not enough: two parameters can be valid at both ends each and
        still refuse a mix (a low ``task.max_distance`` under a high ``task.min_distance``), and Optuna
        would find that mix mid-study. So the corners checked (each range at its low or its high end, each
        choice at one of its values) are a pairwise covering (:func:`_pairwise_corners`): the all-low and
        the all-high corner, then corners until every pair of parameters has met at every pair of their
        levels. For k ranges that is a few more than k corners (12 for ten ranges; each parameter high
        with the rest low and low with the rest high, 2k + 2, would do too), not 2^k, and any refusal
        that two parameters make together is found before the study starts.

        A refusal that needs three or more parameters together is not searched for: such a constraint
        is rare, and each corner is a job that Hydra composes and checks in ~0.4 s, so every corner of
        ten ranges (1024 jobs) would take minutes before each sweep. Should one exist, the trial that
        meets it is refused by its job, marked failed, and the study goes on. At most
        :data:`MAX_CORNERS` corners are checked (choices of many values). The centre (each range's
        middle, on its grid and scale; each choice's middle value) comes last."""
        levels = {k: _ends(d) for k, d in self.distributions.items()}
        corners = _pairwise_corners([len(v) for v in levels.values()], MAX_CORNERS)
        points = [("corner", {k: levels[k][i] for k, i in zip(levels, corner, strict=True)}) for corner in corners]
        centre = {k: _centre(d) for k, d in self.distributions.items()}
        if all(centre != values for _, values in points):  # a space of choices alone: maybe already a corner
            points.append(("centre", centre))
        return points

    def preflight_jobs(self) -> list[tuple[list[str], str]]:
        """The preflight's jobs, each with what it stands for in a refusal (``corner a=1.0, b=3``): one per
        point of :meth:`preflight_points`, the repeats (``average_over``) taken in turn, every one at least once."""
        points = self.preflight_points()
        jobs = []
        for i in range(max(len(points), len(self.repeats))):
            what, values = points[i % len(points)]
            repeat = self.repeats[i % len(self.repeats)]
            shown = ", ".join([*(f"{k}={_value_text(v)}" for k, v in values.items()), *repeat])
            jobs.append((self.job(values, repeat), f"{what} {shown}"))
        return jobs

    def representatives(self) -> list[list[str]]:
        """The preflight's jobs (:meth:`preflight_jobs`) without their descriptions."""
        return [job for job, _ in self.preflight_jobs()]

    def fingerprint(self, settings: Settings, job_config: Mapping[str, Any]) -> str:
        """What makes two sweeps the same study: the space, the task, the repeats, what is optimised and
        which way. The task is the composed job config (``job_config``: the sweep's config without its
        ``hydra`` node, interpolations unresolved), not the override text, so that an edited experiment
        file is another study, and the same overrides in another order are the same one."""
        from optuna.distributions import distribution_to_json

        task = {k: v for k, v in job_config.items() if k != "hydra"}
        return json.dumps({"distributions": {k: json.loads(distribution_to_json(d))
                                             for k, d in sorted(self.distributions.items())},
                           "task": task, "average_over": {k: [_value_text(v) for v in vs]
                                                          for k, vs in self.average_over.items()},
                           "objective": settings.objective, "direction": settings.direction}, sort_keys=True)


def _ends(distribution: Any) -> list[Any]:
    from optuna.distributions import CategoricalDistribution

    if isinstance(distribution, CategoricalDistribution):
        return list(distribution.choices)
    return [distribution.low, distribution.high]


def _centre(distribution: Any) -> Any:
    """The middle of a range, on its scale (log: the geometric mean) and its grid; a choice's middle value."""
    from optuna.distributions import CategoricalDistribution, IntDistribution

    if isinstance(distribution, CategoricalDistribution):
        return distribution.choices[len(distribution.choices) // 2]
    low, high = distribution.low, distribution.high
    middle = math.sqrt(low * high) if distribution.log else (low + high) / 2
    step = distribution.step
    if step is not None:
        middle = low + round((middle - low) / step) * step
    if isinstance(distribution, IntDistribution):
        return int(min(max(round(middle), low), high))
    return float(min(max(middle, low), high))


def _pair(m: int, c: int, n: int, d: int) -> tuple[int, int, int, int]:
    """Parameter m at level c together with parameter n at level d, as the covering keeps it (lower index first)."""
    return (m, c, n, d) if m < n else (n, d, m, c)


def _pairwise_corners(sizes: Sequence[int], limit: int) -> list[list[int]]:
    """Corners of a space whose parameters have ``sizes`` levels each (a range: 2 ends; a choice: its
    values), as level indices, the same every time: the all-first and the all-last corner, then, greedily,
    corners until every pair of parameters has taken every pair of their levels together (a pairwise
    covering array); at most ``limit`` of them. A single parameter: each of its levels."""
    k = len(sizes)
    if k == 1:  # no pairs: every level alone (a choice's every value)
        return [[c] for c in sorted(range(sizes[0]), key=lambda c: (0 < c < sizes[0] - 1, c))][:limit]
    corners = [[0] * k, [n - 1 for n in sizes]]
    corners = corners[:1 if corners[0] == corners[1] else 2][:limit]
    uncovered = {(i, a, j, b) for i in range(k) for j in range(i + 1, k) for a in range(sizes[i])
                 for b in range(sizes[j])}

    def cover(corner: list[int]) -> None:
        uncovered.difference_update((i, corner[i], j, corner[j]) for i in range(k) for j in range(i + 1, k))

    for corner in corners:
        cover(corner)
    while uncovered and len(corners) < limit:
        i, a, j, b = min(uncovered)  # this pair is met by the new corner: the loop ends
        row: dict[int, int] = {i: a, j: b}
        for m in range(k):  # each other parameter takes the level that meets the most pairs still open
            if m not in row:
                gains = [sum(_pair(m, c, n, row[n]) in uncovered for n in row) for c in range(sizes[m])]
                row[m] = gains.index(max(gains))
        corner = [row[m] for m in range(k)]
        corners.append(corner)
        cover(corner)
    return corners


def search_space(arguments: Sequence[str], settings: Settings, parser: Any) -> SearchSpace:
    """The search space of ``arguments`` (``hydra.sweeper.params`` as ``key=value``, then the command
    line's overrides): a ConfigError names the key of a range Optuna cannot take."""
    entries: dict[str, tuple[str, Any]] = {}
    for override in parser.parse_overrides(list(arguments)):
        key = override.get_key_element()
        text = str(override.input_line).partition("=")[2] if override.input_line else ""
        if override.is_delete() or not override.is_sweep_override():
            entries.pop(key, None)
            entries[key] = ("fixed", override.input_line)
            continue
        if override.is_hydra_override():
            raise ConfigError(key, text, "the search space holds the jobs' keys, not Hydra's")
        entries.pop(key, None)
        entries[key] = ("range", _distribution(override, key, text))
    distributions = {k: v for k, (kind, v) in entries.items() if kind == "range"}
    fixed = [v for kind, v in entries.values() if kind == "fixed"]
    bare = {k.lstrip("+~"): k for k in entries}
    for name, values in settings.average_over.items():
        if name in bare:
            kind, value = entries[bare[name]]
            given = value if kind == "fixed" else f"{bare[name]}=<a range>"
            raise ConfigError(f"hydra.sweeper.average_over.{name}", values,
                              f"{name} is also given as {given}: set it in one place")
    repeats = [[f"{k}={_value_text(v)}" for k, v in zip(settings.average_over, combination, strict=True)]
               for combination in itertools.product(*settings.average_over.values())] or [[]]
    if not distributions:
        raise ConfigError("hydra.sweeper.params", "{}", "the search space is empty: give at least one range "
                          "(key=interval(a,b), range(a,b), choice(x,y)) in hydra.sweeper.params or after -m")
    space = SearchSpace(distributions, fixed, repeats, dict(settings.average_over))
    if settings.preset_path is not None:
        prefix = f"{settings.preset_package}." if settings.preset_package else ""
        outside = [k for k in distributions if not k.lstrip("+").startswith(prefix)]
        if outside:
            raise ConfigError("hydra.sweeper.preset.package", settings.preset_package,
                              f"the search-space key {outside[0]} is outside it: the preset holds the keys below "
                              "its package")
    return space


def range_length(value: Any) -> int | None:
    """How many values Hydra's ``range(start, stop[, step])`` takes, counted without listing them (listing
    range(1, 1000000000) would take gigabytes); None where it is not a plain, finite numeric range with a step
    other than 0 (Hydra's own iterator then says what it takes, or what is wrong). The stop is excluded; for
    floats Hydra's accumulated steps can take one value more, just below the stop."""
    start, stop = value.start, value.stop
    step = 1 if value.step is None else value.step
    numbers = (start, stop, step)
    if any(isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in numbers) or not step:
        return None
    count = max(0, math.ceil((stop - start) / step))
    last = start + step * (count - 1)
    if count and (last >= stop if step > 0 else last <= stop):
        count -= 1  # a float quotient that rounded up past the excluded end
    return count


def _long_range(value: Any) -> Any:
    """Optuna's distribution of a range of more than :data:`MAX_EXPANDED_RANGE` values, from its ends and step
    alone; None for a shorter range or one that is not a plain, finite, increasing range (Hydra's iterator then
    expands it, or says what is wrong)."""
    from optuna.distributions import FloatDistribution, IntDistribution

    count = range_length(value)
    step = 1 if value.step is None else value.step
    if count is None or step <= 0 or count <= MAX_EXPANDED_RANGE:
        return None
    last = value.start + step * (count - 1)
    if all(isinstance(x, int) for x in (value.start, value.stop, step)):
        return IntDistribution(value.start, last, step=step)
    return FloatDistribution(float(value.start), float(last), step=float(step))


def _log_range(distribution: Any, key: str, text: str) -> Any:
    from optuna.distributions import IntDistribution

    if not isinstance(distribution, IntDistribution) or distribution.step != 1 or distribution.low < 1:
        raise ConfigError(key, text, "tag(log, range(a, b)) needs integers, a ≥ 1 and a step of 1")
    return IntDistribution(distribution.low, distribution.high, log=True)


def _distribution(override: Any, key: str, text: str) -> Any:
    """Optuna's distribution for one sweep override."""
    from hydra.core.override_parser.types import IntervalSweep, RangeSweep, Transformer
    from hydra.errors import HydraException
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    value = override.value()
    tags = set(getattr(value, "tags", set()) or set())
    if tags - {"log"}:
        raise ConfigError(key, text, f"unknown tag {sorted(tags - {'log'})[0]!r}: the sweeper knows tag(log, …)")
    log = "log" in tags
    if override.is_interval_sweep():
        assert isinstance(value, IntervalSweep)
        low, high = float(value.start), float(value.end)
        if not (math.isfinite(low) and math.isfinite(high)) or not low < high:
            raise ConfigError(key, text, "interval(a, b) needs finite a < b")
        if log and low <= 0:
            raise ConfigError(key, text, "tag(log, interval(a, b)) needs a > 0")
        return FloatDistribution(low, high, log=log)
    if getattr(value, "shuffle", False):
        raise ConfigError(key, text, "shuffle(…) gives a new order each run, and a study must be reproducible: "
                          "give the values in order")
    if override.is_range_sweep():
        assert isinstance(value, RangeSweep)
        long_range = _long_range(value)
        if long_range is not None:
            return long_range if not log else _log_range(long_range, key, text)
        try:
            values = list(override.sweep_iterator())
        except HydraException as error:
            raise ConfigError(key, text, str(error).splitlines()[0]) from None
        if not values or (isinstance(value.step, (int, float)) and value.step <= 0):
            raise ConfigError(key, text, "range(a, b[, step]) holds no value (b is excluded; the step must be > 0)")
        if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            if log and (value.step != 1 or values[0] < 1):
                raise ConfigError(key, text, "tag(log, range(a, b)) needs a ≥ 1 and a step of 1")
            return IntDistribution(values[0], values[-1], log=log, step=1 if log else int(value.step))
        if log:
            raise ConfigError(key, text, "tag(log, …) on a range of floats: use tag(log, interval(a, b))")
        if len(values) == 1:
            return CategoricalDistribution([float(values[0])])
        return FloatDistribution(float(values[0]), float(values[-1]), step=float(value.step))
    if override.is_choice_sweep() or override.is_range_sweep():
        if log:
            raise ConfigError(key, text, "tag(log, …) is for intervals and integer ranges")
        try:
            choices = list(override.sweep_iterator(transformer=Transformer.encode))
        except HydraException as error:
            raise ConfigError(key, text, str(error).splitlines()[0]) from None
        if not choices:
            raise ConfigError(key, text, "the choice holds no value")
        if any(v is not None and not isinstance(v, (str, int, float, bool)) for v in choices):
            raise ConfigError(key, text, "a choice of plain values (numbers, words, config entries), not lists")
        if len(set(map(repr, choices))) < len(choices):
            raise ConfigError(key, text, "the choice names a value twice")
        return CategoricalDistribution(choices)
    raise ConfigError(key, text, "not a search space the Optuna sweeper takes: interval(a, b), "
                      "tag(log, interval(a, b)), range(a, b[, step]) or choice(x, y, …)")
