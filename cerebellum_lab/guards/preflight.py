"""Check every job of a Hydra command before Hydra starts: nothing is written for a refused input.

Hydra creates the run folder, writes ``.hydra/*.yaml`` into it and only then calls the task function,
so a refusal inside the job is too late: it leaves a half-made folder, and with an explicit
``hydra.run.dir=<an earlier run>`` it has already overwritten that run's files. The preflight runs
before: it composes the config of every job the command would launch (the basic sweeper's expansion
of ``-m`` sweeps, ``hydra.sweeper.params`` of an experiment file included; for the Optuna sweeper,
``hydra/sweeper=optuna``, its settings and the jobs of a pairwise covering of its search space: every
pair of parameters at every pair of their range ends and choices, and its centre) with Hydra's compose
API, refuses a key that an ``+key=`` override invents, hands each job's plain config to the command's
own ``check`` (types, ranges, geometry, memory and time), and only then claims a fresh run folder
(:mod:`cerebellum_lab.runtime.run_folder`) that it gives to Hydra as ``hydra.run.dir`` (or
``hydra.sweep.dir``). Informational calls (``--help``, ``--cfg``, ``--info``, shell completion) pass
through unchecked: they run nothing.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException

from cerebellum_lab.config.added_keys import check_added_keys
from cerebellum_lab.errors import BadInputError, ConfigError
from cerebellum_lab.paths import use_user_config_dir
from cerebellum_lab.runtime.run_folder import check_folder_usable, claim_run_folder
from cerebellum_lab.tuning.space import SWEEPER_TARGET, range_length

#: Hydra flags that only print something; the command runs no job.
_INFORMATIONAL = {"-h", "--help", "--hydra-help", "--version", "-c", "--cfg", "-i", "--info", "-sc",
                  "--shell-completion", "--experimental-rerun", "-p", "--package", "--resolve"}
#: Hydra's modes, of which it takes one at a time (and the name each is reported by).
_MODES = {"-m": "--multirun", "--multirun": "--multirun", "-r": "--run", "--run": "--run", "-c": "--cfg",
          "--cfg": "--cfg", "-i": "--info", "--info": "--info", "-sc": "--shell-completion",
          "--shell-completion": "--shell-completion"}
#: A --package: a dotted path of config keys.
_PACKAGE = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*(\.[A-Za-z0-9_][A-Za-z0-9_-]*)*")
#: Flags that only change what ``--cfg`` prints.
_CFG_MODIFIERS = {"-p", "--package", "--resolve"}
#: What ``--info`` takes (Hydra 1.3's argparse choices).
_INFO_CHOICES = ("all", "config", "defaults", "defaults-tree", "plugins", "searchpath")
#: Other Hydra flags (no value).
_OTHER_FLAGS = {"-r", "--run"}
#: Hydra flags followed by a value.
_WITH_VALUE = {"-cp", "--config-path", "-cn", "--config-name", "-cd", "--config-dir"}
#: The largest sweep the preflight checks (each job is composed and checked: about 30 ms each).
MAX_JOBS = 10_000
#: Characters a run folder given to Hydra cannot hold (they would need escaping in its grammar).
_UNSAFE_PATH_CHARACTERS = set("'\"$\\,=[]{}()")


@dataclass
class HydraArgv:
    """A Hydra command line split into flags and overrides."""

    flags: list[str] = field(default_factory=list)
    overrides: list[str] = field(default_factory=list)
    multirun: bool = False
    run: bool = False
    informational: bool = False
    config_name: str | None = None
    config_dir: str | None = None
    config_path: str | None = None
    cfg: str | None = None  # --cfg job|hydra|all
    package: str | None = None  # --package (with --cfg: the part of the config to print)
    modes: list[str] = field(default_factory=list)  # Hydra's modes given (it takes one): --run, --cfg, --info, …
    info_value_at: int | None = None  # where --info's value "all" goes in the argv, when an override follows it


def split_argv(argv: Sequence[str]) -> HydraArgv:
    """Hydra's flags (``--flag value`` or ``--flag=value``) apart from the overrides; unknown flags refused."""
    parsed = HydraArgv()
    items = list(argv)
    i = 0
    while i < len(items):
        item = items[i]
        i += 1
        if not item.startswith("-"):
            parsed.overrides.append(item)
            continue
        name, inline, value = item.partition("=") if item.startswith("--") else (item, "", "")
        parsed.flags.append(item)
        if name in _MODES:
            parsed.modes.append(_MODES[name])
        if name == "--experimental-rerun":  # Hydra's rerun unpickles .hydra/config.pickle: no pickle is read here
            raise ConfigError(name, inline and value or (items[i] if i < len(items) else ""), "is not supported: it "
                              "loads a pickled config, and this project reads no pickle; run again with the overrides "
                              "in the run folder's .hydra/overrides.yaml")
        if name in ("-m", "--multirun"):
            parsed.multirun = True
        elif name in ("-r", "--run"):
            parsed.run = True
        elif name in ("-sc", "--shell-completion"):  # its value follows: install=SHELL, uninstall=SHELL, query=…
            parsed.informational = True
            if not inline:
                value = items[i] if i < len(items) else ""
                parsed.flags.append(value)
                i += 1
            if not re.fullmatch(r"(install|uninstall)=(bash|zsh|fish)|query=.*", value, flags=re.DOTALL):
                raise ConfigError(name, value, "takes install=SHELL or uninstall=SHELL (bash, zsh or fish)")
        elif name in ("-i", "--info"):  # its optional value follows (Hydra's argparse choices)
            parsed.informational = True
            if not inline and i < len(items) and not items[i].startswith("-") and "=" not in items[i]:
                value = items[i]
                parsed.flags.append(value)
                i += 1
            elif not inline and i < len(items) and "=" in items[i]:  # an override: Hydra's argparse would take it
                parsed.info_value_at = i
            if value and value not in _INFO_CHOICES:
                raise ConfigError(name, value, f"choose one of {', '.join(_INFO_CHOICES)} (or none: all)")
        elif name in _INFORMATIONAL:
            parsed.informational = True
            if name in ("-c", "--cfg", "-p", "--package"):
                if not inline:  # its value follows
                    value = items[i] if i < len(items) else ""
                    parsed.flags.append(value)
                    i += 1
                if name in ("-p", "--package"):
                    parsed.package = value
                elif value not in ("job", "hydra", "all"):
                    raise ConfigError(name, value, "choose job, hydra or all")
                else:
                    parsed.cfg = value
        elif name in _WITH_VALUE:
            if not inline:
                value = items[i] if i < len(items) else ""
                parsed.flags.append(value)
                i += 1
            if name in ("-cn", "--config-name"):
                parsed.config_name = value
            elif name in ("-cd", "--config-dir"):
                parsed.config_dir = value
            else:
                parsed.config_path = value
        elif name not in _OTHER_FLAGS:
            raise ConfigError(name, "", "is not an option; options: -m/--multirun, --cfg job|hydra|all, --info, "
                              "--config-dir DIR, --config-name NAME, --help, --hydra-help")
    return parsed


def _is_group(key: str) -> bool:
    return bool(GlobalHydra.instance().config_loader().get_group_options(key.replace(".", "/")))


def _resolved(node: Any) -> Any:
    """A config node as plain data, its interpolations resolved where they can be (``${oc.env:RAY_ADDRESS,auto}``);
    one that cannot be resolved here is left as written."""
    try:
        return OmegaConf.to_container(node, resolve=True)
    except Exception:  # noqa: BLE001 - an interpolation only the launcher's process can resolve
        return OmegaConf.to_container(node, resolve=False)


def _refuse_a_sweep_without_multirun(base: DictConfig, overrides: Sequence[str]) -> None:
    """An experiment that declares a sweep (``hydra.sweeper.params``), run without ``-m``: Hydra would run one job
    of its defaults and say nothing of the sweep."""
    params = OmegaConf.select(base, "hydra.sweeper.params", default=None)
    if not params:
        return
    chosen = [o for o in overrides if o.lstrip("+").startswith("experiment=")]
    key, value = (chosen[-1].lstrip("+").partition("=")[::2] if chosen else ("hydra.sweeper.params", ""))
    swept = ", ".join(str(k) for k in params)
    raise ConfigError(key, value or list(params), f"declares a sweep over {swept}; run it with -m (without it, "
                      "one job of the defaults would run)")


def check_switch_overrides(config: DictConfig, job: list[str], parser: OverridesParser) -> None:
    """A switch (a key the config holds as true or false) given on the command line must be given as true or
    false: OmegaConf's bool reads ``2``, ``yes`` or ``off`` as one, so ``controller.smith.use_e_pred=2`` would
    run as true without a word."""
    for override in parser.parse_overrides(job):
        if override.is_delete() or _is_group(override.key_or_group) or override.is_sweep_override():
            continue
        key = override.key_or_group
        if key.startswith("hydra.") or not isinstance(OmegaConf.select(config, key, default=None), bool):
            continue
        if not isinstance(override.value(), bool):
            raise ConfigError(key, override.get_value_element_as_str(), "must be true or false")


def _job_configs(config_name: str, argv: HydraArgv, parser: OverridesParser
                 ) -> tuple[DictConfig, list[list[str]], list[str] | None]:
    """The base config (with the hydra node), every job's override list, as the basic sweeper makes them,
    and, for the Optuna sweeper, what each job stands for (its point of the search space; else None)."""
    check_renamed_controller(list(argv.overrides))
    for item in argv.overrides:  # one at a time, so that a syntax error names its override
        try:
            parser.parse_overrides([item])
        except HydraException as error:
            key, _, value = item.partition("=")
            why = str(error).splitlines()[0].split("; See https")[0]
            raise ConfigError(key.lstrip("+~") or item, value, f"is not valid override syntax ({why})") from None
    parsed = parser.parse_overrides(argv.overrides)
    check_repeated_keys(parsed)
    fixed = [o.input_line for o in parsed if not o.is_sweep_override()]
    base = _compose_naming(config_name, fixed)
    if not argv.multirun:
        if any(o.is_sweep_override() for o in parsed):
            sweep = next(o for o in parsed if o.is_sweep_override())
            raise ConfigError(sweep.key_or_group, sweep.input_line.partition("=")[2],
                              "a list of values is a sweep: add -m (--multirun), or give one value")
        return base, [argv.overrides], None
    target = str(OmegaConf.select(base, "hydra.sweeper._target_", default=""))
    params = OmegaConf.select(base, "hydra.sweeper.params", default=None) or {}
    arguments = [f"{k}={v}" for k, v in params.items()] + list(argv.overrides)
    if target == SWEEPER_TARGET:
        jobs, labels = zip(*_optuna_jobs(base, arguments, parser), strict=True)
        return base, list(jobs), list(labels)
    if not target.endswith("BasicSweeper"):
        return base, [fixed], None  # another sweeper chooses its own jobs: check the fixed part
    parsed_all = parser.parse_overrides(arguments)
    last = {override.get_key_element(): override for override in parsed_all}  # Hydra keeps a key's last value
    count, sizes = 1, {}
    for override in last.values():
        if override.is_sweep_override():
            sizes[override.input_line] = size = _sweep_size(override)
            count *= size
    if count > MAX_JOBS:
        largest = max(sizes, key=lambda line: sizes[line])
        key, _, value = largest.partition("=")
        raise ConfigError(key, value, f"{sizes[largest]} values, {count} jobs in all: a sweep is checked job by job "
                          f"before it starts, at most {MAX_JOBS} jobs; split it into several sweeps")
    return base, _basic_sweep_jobs(parsed_all), None


def _basic_sweep_jobs(overrides: list[Any]) -> list[list[str]]:
    """The jobs Hydra's basic sweeper makes of ``overrides`` (its ``split_arguments``, through the public
    override API only): one list per key in first-seen order, a key's last value kept, their product."""
    values: dict[str, list[str]] = {}
    for override in overrides:
        key = override.get_key_element()
        if override.is_sweep_override():  # discrete: _sweep_size refused the others before this
            values[key] = [f"{key}={value}" for value in override.sweep_string_iterator()]
        else:
            values[key] = [f"{key}={override.get_value_element_as_str()}"]
    return [list(job) for job in itertools.product(*values.values())]


def _sweep_size(override: Any) -> int:
    """How many values a basic sweep's override takes, counted without listing a range (range(0, 10⁸) would
    take gigabytes); refuses one that takes none (a glob that matches nothing: the sweep would run no job, and
    leave its folder) and the sweeps the basic sweeper cannot take."""
    from hydra.core.override_parser.types import RangeSweep

    key, _, text = override.input_line.partition("=")
    if not override.is_discrete_sweep():  # interval(a, b): a search space, not a list of jobs
        raise ConfigError(key, text, "interval(a, b) is a search space: it needs hydra/sweeper=optuna (the basic "
                          "sweeper takes a list, range(…) or glob(…))")
    value = override.value()
    if isinstance(value, RangeSweep):
        if value.step == 0:
            raise ConfigError(key, text, "range(a, b[, step]) needs a step other than 0")
        size = range_length(value)
        if size is not None and size > MAX_JOBS:
            return size
    size = len(list(override.sweep_string_iterator()))
    if size == 0:
        raise ConfigError(key, text, "the sweep takes no value (a glob that matches nothing, or an empty range): "
                          "it would run no job")
    return size


def check_repeated_keys(parsed: Sequence[Any]) -> None:
    """A key swept and given again on one command line: Hydra keeps the last one silently, so
    ``-m seed=0,1 seed=2,3`` ran only seeds 2 and 3. A fixed value given twice stays Hydra's (the last one
    wins: scripts append an override to change an earlier one)."""
    seen: dict[str, Any] = {}
    for override in parsed:
        if override.is_delete():
            continue
        key = override.get_key_element().lstrip("+")
        earlier = seen.get(key)
        if (earlier is not None and earlier.input_line != override.input_line
                and (earlier.is_sweep_override() or override.is_sweep_override())):
            value = override.input_line.partition("=")[2]
            raise ConfigError(key, value, f"is given twice ({earlier.input_line} and {override.input_line}), and a "
                              "sweep would be dropped without a word; give it once")
        seen[key] = override


def check_renamed_controller(overrides: list[str]) -> None:
    """``controller.name=dm`` renames the controller config chosen (jacobian by default) without its keys: the
    controller is chosen by its config, ``controller=dm``."""
    for item in overrides:
        key, sep, value = item.partition("=")
        if sep and key.lstrip("+~") == "controller.name":
            raise ConfigError("controller.name", value, f"names the chosen controller config's type; choose the "
                              f"controller with controller={value} (configs/controller/), not by renaming another")


def _optuna_jobs(base: DictConfig, arguments: list[str], parser: OverridesParser) -> list[tuple[list[str], str]]:
    """The Optuna sweeper (``hydra/sweeper=optuna``): its settings and search space checked, its storage
    and preset files writable, an existing study of that name made for this search space; the jobs to
    check are the corners of a pairwise covering of the search space and its centre, each with its point
    (cerebellum_lab.tuning.space.SearchSpace.preflight_jobs)."""
    from cerebellum_lab.tuning.space import check_settings, preset_file, search_space
    from cerebellum_lab.tuning.study import existing_trials

    HydraConfig.instance().set_config(base)
    node = OmegaConf.to_container(OmegaConf.select(base, "hydra.sweeper"), resolve=True)
    settings = check_settings(node if isinstance(node, dict) else {})
    space = search_space(arguments, settings, parser)
    files = [("hydra.sweeper.storage", settings.storage, settings.sqlite_file)]
    if settings.preset_path is not None:
        files.append(("hydra.sweeper.preset.path", settings.preset_path, preset_file(settings.preset_path)))
    for key, text, file in files:
        if file is None:
            continue
        if file.exists() and (not file.is_file() or file.is_symlink()):
            raise ConfigError(key, text, f"{file} exists and is not a regular file")
        try:
            check_folder_usable(str(file.absolute().parent), key)
            why = None
        except ConfigError as error:
            why = error.allowed
        if why is not None:
            raise ConfigError(key, text, why)
    job_config = OmegaConf.to_container(base, resolve=False)
    assert isinstance(job_config, dict)
    existing_trials(settings, space.fingerprint(settings, job_config))  # refuses a study made for another task
    return space.preflight_jobs()


def _sampler_option_refusal(error: BaseException, overrides: Sequence[str]) -> ConfigError | None:
    """The one-line refusal of a sampler option the chosen sampler lacks (``hydra/sweeper/sampler=random``
    with TPE's ``hydra.sweeper.sampler.n_startup_trials``), from the composition error: its settings node
    has no such key. None for any other error."""
    from cerebellum_lab.tuning.space import SAMPLERS, sampler_option_refused

    chain: list[BaseException] = []
    current: BaseException | None = error
    while current is not None and current not in chain:
        chain.append(current)
        current = current.__cause__ or current.__context__
    prefix = "hydra.sweeper.sampler."
    for item in chain:
        key = str(getattr(item, "full_key", None) or "")
        node = getattr(item, "object_type", None)
        target = getattr(node, "_target_", None)
        option = key[len(prefix):]
        if (not isinstance(item, (ConfigKeyError, ConfigAttributeError)) or not key.startswith(prefix) or "." in option
                or target not in SAMPLERS or not dataclasses.is_dataclass(node)
                or option in {f.name for f in dataclasses.fields(node)}):
            continue  # not "no such key in the sampler's node" (a bad value of one it has is Hydra's to word)
        given = [o.partition("=")[2] for o in overrides if o.partition("=")[0].lstrip("+~") == key]
        if given:
            return sampler_option_refused(option, str(target), given[-1])
        where = re.match(r"In '([^']+)'", str(chain[0]))  # Hydra names the config file that sets it
        return sampler_option_refused(option, str(target), where=where.group(1) if where else None)
    return None


def _compose_naming(name: str, overrides: list[str]) -> DictConfig:
    """``compose`` (with the hydra node); when it fails on an error that names nothing, the override that
    alone makes it fail is named; a sampler option the chosen sampler lacks is refused with its options."""
    refusal = None
    try:
        return _compose_naming_override(name, overrides)
    except (HydraException, OmegaConfBaseException) as error:
        refusal = (_sampler_option_refusal(error, overrides) or _paper_dm_refusal(error, overrides)
                   or _nested_group_refusal(error, overrides) or _old_schema_refusal(error))
        if refusal is None:
            raise
    raise refusal  # outside the except clause: the one line is not joined to Hydra's report


def _paper_dm_refusal(error: BaseException, overrides: list[str]) -> ConfigError | None:
    """``paper_dm=best`` with a controller that has no DM inside (Hydra: "Could not override
    'controller@controller.dm'"): say what it is for and what to choose instead."""
    if "controller@controller.dm" not in str(error):
        return None
    chosen = [item.partition("=")[2] for item in overrides if item.lstrip("+~").startswith("paper_dm=")]
    if not chosen or chosen[-1] == "paper":
        return None
    return ConfigError("paper_dm", chosen[-1], "puts the better DM inside controller=dm_cb (as controller.dm), the "
                       "paper experiments' controller; add controller=dm_cb (or run cerebellum-lab-paper), or use "
                       "controller=dm for the better map alone")


#: Schemas that earlier releases named as a defaults entry beside the file, and where they are now.
OLD_SCHEMAS = {"network_schema": "/schema/network@_here_"}


def _old_schema_refusal(error: BaseException) -> BadInputError | None:
    """A config file written for an earlier release, whose defaults list names a schema by its old name
    (``- network_schema``): Hydra says only "Could not load 'network/network_schema'"; say what it is now."""
    found = re.search(r"In '([^']+)': Could not load '(?:[\w/]+/)?(\w+)'", str(error))
    if found is None or found.group(2) not in OLD_SCHEMAS:
        return None
    file, old = found.groups()
    return BadInputError(f"{file}.yaml: its defaults list names {old!r}, the schema's name before this release; "
                         f"write '- {OLD_SCHEMAS[old]}' instead (then '- _self_')")


def _nested_group_refusal(error: BaseException, overrides: list[str]) -> ConfigError | None:
    """A preset of a group that lives inside one choice of its parent (``controller/cb=hand``, the cerebellum's,
    inside ``controller=dm_cb``) given with another choice: Hydra says "Could not override 'controller/cb'. No
    match in the defaults list." and suggests appending it; say which choice of the parent has it."""
    found = re.search(r"Could not override '([\w/]+)/(\w+)'\. No match in the defaults list", str(error))
    if found is None:
        return None
    parent, child = found.groups()
    group = f"{parent}/{child}"
    given = [item.partition("=")[2] for item in overrides if item.lstrip("+~").partition("=")[0] == group]
    chosen = [item.partition("=")[2] for item in overrides if item.lstrip("+~").partition("=")[0] == parent]
    from cerebellum_lab.paths import CONFIG_DIR

    owners = sorted(p.stem for p in (CONFIG_DIR / parent).glob("*.yaml")
                    if re.search(rf"^\s*-\s*{child}\s*:", p.read_text(encoding="utf-8"), re.MULTILINE))
    where = f"{parent}={chosen[-1]}" if chosen else f"the default {parent}"
    inside = " or ".join(f"{parent}={o}" for o in owners) or f"another {parent}"
    return ConfigError(group, given[-1] if given else "", f"is a preset inside {inside}; {where} has no {child}: "
                       f"add {parent}={owners[0] if owners else '…'}")


def _compose_naming_override(name: str, overrides: list[str]) -> DictConfig:
    try:
        return compose(name, overrides, return_hydra_config=True)
    except (ValueError, TypeError, KeyError, AssertionError) as error:
        if isinstance(error, BadInputError):
            raise
        for item in overrides:
            try:
                compose(name, [item], return_hydra_config=True)
            except Exception:  # noqa: BLE001 - this override alone fails: it is the one to name
                key, _, value = item.partition("=")
                raise ConfigError(key.lstrip("+~"), value, f"cannot be composed ({type(error).__name__}: "
                                  f"{str(error).splitlines()[0][:160] if str(error) else ''})") from None
        raise


def _check_subdir(config: DictConfig, seen: set[str]) -> None:
    """A sweep job's folder must be a new relative path inside the sweep folder, one per job."""
    subdir = OmegaConf.select(config, "hydra.sweep.subdir")
    text = str(subdir) if subdir is not None else ""
    parts = Path(text).parts
    if not text.strip() or Path(text).is_absolute() or ".." in parts:
        raise ConfigError("hydra.sweep.subdir", text, "must be a relative folder inside the sweep folder (no '..')")
    if text in seen:
        raise ConfigError("hydra.sweep.subdir", text, "names the same folder for two jobs; include ${hydra.job.num}")
    seen.add(text)


def _safe_path(key: str, path: Path) -> str:
    if _UNSAFE_PATH_CHARACTERS & set(str(path)):
        characters = "".join(sorted(_UNSAFE_PATH_CHARACTERS))
        raise ConfigError(key, str(path), f"a run folder path cannot contain any of {characters}")
    return str(path)


def preflight(argv: Sequence[str], config_dir: Path, config_name: str, check: Callable[[dict[str, Any]], None],
              job_name: str, open_mappings: Sequence[str] = ()) -> list[str]:
    """Check every job of ``argv``; claim its run (or sweep) folder; return the argv to give Hydra.

    Raises a ``BadInputError`` (or Hydra's/OmegaConf's composition error) for the first bad job,
    before anything is written.
    """
    args = split_argv(argv)
    if args.config_dir is not None and not Path(args.config_dir).is_dir():
        raise ConfigError("--config-dir", args.config_dir, "must be an existing folder of config groups")
    use_user_config_dir(args.config_dir)  # first in every search path from here on: the compose API's and Hydra's
    if args.informational and args.multirun:
        raise ConfigError("--multirun", "with " + " ".join(f for f in args.flags if f not in ("-m", "--multirun")),
                          "Hydra takes one of --multirun, --cfg, --info, --help, --shell-completion at a time")
    modes = list(dict.fromkeys(args.modes))
    if len(modes) > 1:
        raise ConfigError(modes[0], "with " + " ".join(modes[1:]), "Hydra takes one of --run, --multirun, --cfg, "
                          "--info, --shell-completion at a time")
    if args.package is not None and args.package != "_global_" and not _PACKAGE.fullmatch(args.package):
        raise ConfigError("--package", args.package, "must be a dotted path of config keys, e.g. task or "
                          "controller.name (or _global_)")
    modifiers = [f for f in args.flags if f.partition("=")[0] in _CFG_MODIFIERS]
    if modifiers and args.cfg is None:  # Hydra ignores them alone and runs the job: refuse, so nothing runs unchecked
        raise ConfigError(modifiers[0].partition("=")[0], args.package or "", "applies only with --cfg job|hydra|all "
                          "(it chooses what the printed config shows); without --cfg nothing is printed")
    if args.informational:
        if args.cfg is not None and (args.package not in (None, "_global_") or "--resolve" in args.flags):
            _check_package(args, Path(args.config_path or config_dir), args.config_name or config_name)
        if args.info_value_at is not None:  # --info then an override: give --info its value, as Hydra would not
            return [*argv[: args.info_value_at], "all", *argv[args.info_value_at:]]
        return list(argv)
    if args.run and args.multirun:
        raise ConfigError("--run", "with --multirun", "Hydra takes one of --run and --multirun at a time")
    # a relative --config-path is Hydra's to resolve (against the app's module), an absolute one is checked here
    if args.config_path is not None and Path(args.config_path).is_absolute() and not Path(args.config_path).is_dir():
        raise ConfigError("--config-path", args.config_path, "must be an existing folder holding the primary config")
    name = args.config_name or config_name
    name = name[: -len(".yaml")] if name.endswith(".yaml") else name  # Hydra takes either form
    overrides = list(args.overrides)
    primary = Path(args.config_path) if args.config_path is not None else Path(config_dir)
    known_roots = args.config_path is None or Path(args.config_path).is_absolute()
    if known_roots and args.config_name is not None and not any((root / f"{name}.yaml").is_file() for root in
                                                [primary, *([Path(args.config_dir)] if args.config_dir else [])]):
        raise ConfigError("--config-name", name, f"no {name}.yaml in the config folders ({primary}"
                          + (f", {args.config_dir}" if args.config_dir else "") + ")")
    GlobalHydra.instance().clear()
    try:
        return _checked_argv(args, overrides, primary, name, check, job_name, open_mappings)
    except (ValueError, TypeError, KeyError, RecursionError, AssertionError) as error:  # not Hydra's own errors
        if isinstance(error, BadInputError):
            raise
        if isinstance(error, UnicodeDecodeError):
            roots = [primary] + ([Path(args.config_dir)] if args.config_dir else [])
            for bad in (f for root in roots for f in sorted(root.rglob("*.yaml"))):
                try:
                    bad.read_bytes().decode("utf-8")
                except UnicodeDecodeError as decoding:
                    raise BadInputError(f"{bad}: not UTF-8 text ({decoding.reason} at byte {decoding.start})") from None
        # an interpolation that cannot be resolved: OmegaConf names the key (full_key); name its override
        failed = [o for o in overrides if o.partition("=")[0].lstrip("+~") == getattr(error, "full_key", None)]
        if failed and "${" in failed[-1]:
            key, _, value = failed[-1].partition("=")
            raise ConfigError(key.lstrip("+~"), value, f"its interpolation cannot be resolved ({type(error).__name__}: "
                              f"{str(error).splitlines()[0]})") from None
        raise BadInputError(f"the config cannot be composed: {type(error).__name__}: {error}") from None
    finally:
        GlobalHydra.instance().clear()


def _check_package(args: HydraArgv, config_dir: Path, name: str) -> None:
    """``--cfg … --package P``: P must select a node of what ``--cfg`` prints (Hydra says "not found" and
    exits 1 otherwise); with ``--resolve``, every value must resolve (Hydra would print half the config, then
    fail). A config that cannot be composed is left to Hydra to report."""
    package = args.package
    name = name[: -len(".yaml")] if name.endswith(".yaml") else name
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(str(config_dir.absolute()), version_base="1.3"):
            config = compose(name, list(args.overrides), return_hydra_config=True)
    except Exception:  # noqa: BLE001 - Hydra's own report of the composition comes next
        return
    finally:
        GlobalHydra.instance().clear()
    shown = {"job": [k for k in config if k != "hydra"], "hydra": ["hydra"], "all": list(config)}[str(args.cfg)]
    view = OmegaConf.masked_copy(config, shown)
    if "--resolve" in args.flags and args.cfg == "job":  # a value that cannot be resolved: its override, named
        _check_resolves(view, args.overrides)
    if package is None or package == "_global_":
        return
    try:
        found = package != "" and OmegaConf.select(view, package, throw_on_missing=False) is not None
    except OmegaConfBaseException:  # a value that resolves only inside the app (${hydra:…}): it is there
        found = True
    if not found:
        null = package != "" and OmegaConf.select(view, package, default="absent") is None
        raise ConfigError("--package", package, ("is null in the config, so there is nothing to print; "
                          if null else f"selects nothing that --cfg {args.cfg} shows; ") + "give a key of it "
                          f"(top level: {', '.join(sorted(str(k) for k in shown))}) or a dotted path below one")


def _check_resolves(view: DictConfig, overrides: Sequence[str]) -> None:
    """``--cfg job --resolve``: every interpolation resolves, or one line naming the override that made it."""
    problem = None
    try:
        OmegaConf.to_container(view, resolve=True)
    except OmegaConfBaseException as error:
        failed = [o for o in overrides if o.partition("=")[0].lstrip("+~") == getattr(error, "full_key", None)]
        problem = (failed[-1], str(error).splitlines()[0]) if failed else (None, str(error).splitlines()[0])
    if problem is not None:
        override, text = problem
        if override is None:
            raise BadInputError(f"the config cannot be resolved: {text}")
        key, _, value = override.partition("=")
        raise ConfigError(key.lstrip("+~"), value, f"its interpolation cannot be resolved ({text})")


def _at_point(error: BaseException, point: str) -> BadInputError:
    """An Optuna preflight job's refusal: its one line, then the point of the search space that made it
    (a mix of range ends names no single bad value)."""
    from cerebellum_lab.guards.one_line import error_text

    return BadInputError(f"{error_text(error)} (at the search space's {point}; the preflight checks every "
                         "pair of hydra.sweeper.params at every pair of their ends before the study starts)")


def _check_one(name: str, number: int, job: list[str], parser: OverridesParser, args: HydraArgv,
               subdirs: set[str], check: Callable[[dict[str, Any]], None], open_mappings: Sequence[str]) -> None:
    """Compose job ``number`` with Hydra's compose API and hand its plain config to ``check``."""
    check_added_keys(name, job, parser, open_mappings)
    config = _compose_naming(name, job)
    check_switch_overrides(config, job, parser)
    if args.multirun:
        OmegaConf.update(config, "hydra.job.num", number, force_add=True)
    HydraConfig.instance().set_config(config)
    if args.multirun:
        _check_subdir(config, subdirs)
    job_part = OmegaConf.masked_copy(config, [k for k in config if k != "hydra"])
    check(OmegaConf.to_container(job_part, resolve=True))  # type: ignore[arg-type]


def _checked_argv(args: HydraArgv, overrides: list[str], config_dir: Path, name: str,
                  check: Callable[[dict[str, Any]], None], job_name: str, open_mappings: Sequence[str]) -> list[str]:
    from cerebellum_lab.guards.one_line import BAD_INPUT_TYPES

    with initialize_config_dir(str(Path(config_dir).absolute()), version_base="1.3", job_name=job_name):
        parser = OverridesParser.create(config_loader=GlobalHydra.instance().config_loader())
        base, jobs, points = _job_configs(name, args, parser)
        if not args.multirun:
            _refuse_a_sweep_without_multirun(base, overrides)
        else:
            from cerebellum_lab.guards.launcher_checks import check_launcher

            check_launcher({"launcher": _resolved(base.hydra.launcher)})
        subdirs: set[str] = set()
        for number, job in enumerate(jobs):
            refusal = None
            try:
                _check_one(name, number, job, parser, args, subdirs, check, open_mappings)
            except BAD_INPUT_TYPES as error:
                if points is None:
                    raise
                refusal = _at_point(error, points[number])
            if refusal is not None:
                raise refusal  # outside the except clause: the one line is not joined to the first
        HydraConfig.instance().set_config(base)
        job_name_value = str(OmegaConf.select(base, "hydra.job.name", default="") or "")
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", job_name_value):
            raise ConfigError("hydra.job.name", job_name_value, "must be a plain name (letters, digits, _ . -): it "
                              "names the job's log file")
        key = "hydra.sweep.dir" if args.multirun else "hydra.run.dir"
        value = OmegaConf.select(base, key)
        if not isinstance(value, str) or not value.strip():
            raise ConfigError(key, value, "must be a folder path (a new one, or an empty folder)")
        folder = Path(value)
        subdir = OmegaConf.select(base, "hydra.output_subdir", default=".hydra")
        # hidden, as Hydra's .hydra: every file and folder a job writes (summary.json, with_cb, …) is not
        if subdir is not None and (not isinstance(subdir, str) or len(subdir) > 100
                                   or not re.fullmatch(r"\.[A-Za-z0-9_-][A-Za-z0-9_.-]*", subdir)):
            raise ConfigError("hydra.output_subdir", subdir, "must be a hidden folder name (a dot, then letters, "
                              "digits, _ . -; at most 100 characters), as Hydra's .hydra, or null: the job's own "
                              "files and folders are not hidden, so it can never be one of them")
    explicit = any(o.partition("=")[0].lstrip("+") == key for o in overrides)
    claimed = claim_run_folder(_safe_path(key, folder.absolute()), key, explicit=explicit, subdir=subdir)
    kept = [o for o in overrides if o.partition("=")[0].lstrip("+") != key]
    return [*args.flags, *kept, f"{key}='{_safe_path(key, claimed)}'"]  # quoted: spaces, non-ASCII


def claimed_folder(argv: Sequence[str]) -> Path | None:
    """The run or sweep folder the preflight put into ``argv`` (None for an informational call)."""
    for item in reversed(list(argv)):
        key, sep, value = item.partition("=")
        if sep and key in ("hydra.run.dir", "hydra.sweep.dir"):
            return Path(value.strip("'"))
    return None


def run_in_claimed_folder(entry: Callable[[], Any], argv: Sequence[str]) -> Any:
    """Run the Hydra app; if it fails before any result is written, remove the folder the preflight
    claimed (Hydra's own errors after the claim: a launcher that refuses its settings, …)."""
    from cerebellum_lab.runtime.run_folder import remove_unfinished

    try:
        return entry()
    except BaseException as stop:
        if not (isinstance(stop, SystemExit) and stop.code in (0, None)):
            remove_unfinished(claimed_folder(argv))
        raise
