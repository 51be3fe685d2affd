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
each with a :class:`~cerebellum_lab.errors.ConfigError` naming the key; :meth:`SearchSpace.representatives`
gives the preflight one job per end of every range (and per choice), which it composes and checks like
any other job. Nothing here writes a file.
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
#: anything importable below it).
SAMPLERS = ("optuna.samplers.TPESampler", "optuna.samplers.RandomSampler")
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


def _integer(key: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(key, value, f"must be an integer ≥ {low}")
    return value


def check_settings(node: Mapping[str, Any]) -> Settings:
    """The sweeper's settings (a plain, resolved ``hydra.sweeper``), or a ConfigError naming the key."""
    key = "hydra.sweeper"
    n_trials = _integer(f"{key}.n_trials", node.get("n_trials"), 1)
    n_jobs = _integer(f"{key}.n_jobs", node.get("n_jobs"), 1)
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
    sampler = node.get("sampler")
    target = sampler.get("_target_") if isinstance(sampler, Mapping) else None
    if target not in SAMPLERS:
        raise ConfigError(f"{key}.sampler._target_", target, f"must be one of {', '.join(SAMPLERS)}: "
                          "hydra/sweeper/sampler=tpe or random")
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
    preset = node.get("preset") or {}
    path, package = preset.get("path"), preset.get("package") or ""
    if path is not None and (not isinstance(path, str) or not path.endswith(".yaml")):
        raise ConfigError(f"{key}.preset.path", path, "must be the path of a .yaml file (pkg://<package>/<file> "
                          "inside an installed package), or null (no preset)")
    if not isinstance(package, str) or (package and not _DOTTED.fullmatch(package)):
        raise ConfigError(f"{key}.preset.package", package, "must be a dotted config key (controller.cb) or ''")
    return Settings(direction=direction, objective=objective, study_name=name, storage=storage, n_trials=n_trials,
                    n_jobs=n_jobs, max_wall_s=None if wall is None else float(wall), sampler=dict(sampler),
                    average_over={str(k): list(v) for k, v in average.items()}, preset_path=path,
                    preset_package=package)


def preset_file(path: str) -> Path:
    """``path`` on disk: ``pkg://<package>/<file>`` inside an importable package's folder, else as given."""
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

    def representatives(self) -> list[list[str]]:
        """Jobs for the preflight: every range's low end and its high end, every choice, every repeat."""
        ends = {k: _ends(d) for k, d in self.distributions.items()}
        count = max([len(self.repeats), *(len(v) for v in ends.values())])
        return [self.job({k: v[i % len(v)] for k, v in ends.items()}, self.repeats[i % len(self.repeats)])
                for i in range(count)]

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
