"""What an export reads from one run folder, all of it checked before anything is written.

A run folder (written by :func:`cerebellum_lab.closed_loop.phase.run_phase`: a servo run, or one phase of
a paper experiment) holds ``config.yaml`` (the resolved config), ``summary.json`` (with the run's
``provenance``) and ``log.mcap``. The spikes come from the log's spike-raster topics, read with the public
reader :func:`cerebellum_lab.recording.read_run` only (so a change of encoding inside the log is the
reader's business). The populations come from the networks the run's config names, so that every neuron
of a recorded population gets a row, silent ones included, and its index is checked against the size.

Spike times, and which clock. A raster message is stamped with the loop's simulated time ``t`` of its
control period; the engine steps 1 ms (NeMo's step). Each control period runs several network windows
(settling, the provisional and the final prediction, the teaching window) and logs the spikes of one
(the cerebellum's final prediction), so the network's own clock runs ahead of the loop's (about 300 steps
per 80-ms period). A raster's ``steps`` count from the first step of its window and ``first_step`` is
that step on the network's clock (``cerebellum_lab.recording.schemas``), so a spike is at ``t + step ·
1 ms`` on the loop's clock and at ``(first_step + step) · 1 ms`` on the network's: both exact. Logs
written before ``first_step`` existed carry the network's absolute step in ``steps`` (the reader gives
``first_step`` 0): a step past one period's is the sign. There the window's first step is not in the log,
so the loop time of a spike within its period is unknown, and such a topic is exported on the network's
clock. Either way every spike also keeps ``period_time`` (the ``t`` of the period that logged it) and
``network_time``, so spikes align exactly with the rest of the run.
"""

from __future__ import annotations

import hashlib
import re
import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cerebellum_lab.config.validate import MAX_SEED
from cerebellum_lab.errors import BadInputError, ConfigError, FileFormatError, format_value
from cerebellum_lab.network.footprint import footprint
from cerebellum_lab.network.spec import NetworkSpec, PopulationSpec, laid_out_config, network_spec_from_config
from cerebellum_lab.recording import Plane, is_complete, read_run
from cerebellum_lab.storage import run_dir as rd
from cerebellum_lab.storage.file_checks import read_json, yaml_error_line

#: The engine's step (NeMo's): a raster's step index times this is the spike's offset in seconds.
STEP_S = 1e-3
#: The clocks a spike time can be on (see the module's doc).
LOOP_CLOCK, NETWORK_CLOCK = "loop", "network"
#: What a run folder holds (``runs/README.md``).
RUN_FILES = f"{rd.CONFIG}, {rd.SUMMARY} and {rd.LOG}"
#: Namespace of the identifiers: uuid5(namespace, digest of the run's files) is the same for the same run.
IDENTIFIER_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "urn:cerebellum-lab:run")
#: A spike topic named ``/<network>/<population>_spikes`` (e.g. ``/cerebellum/dcn_spikes``).
#: What one neuron's row of the NWB units table costs while it is built (its Python dict, its three spike
#: arrays and their index entries; measured ≈ 1.5 kB on CPython 3.11, rounded up).
BYTES_PER_UNIT = 2048
_SPIKE_TOPIC = re.compile(r"^/(?P<network>[^/]+)/(?P<population>[^/]+)_spikes$")


@dataclass(frozen=True)
class Population:
    """One population of a network the run simulated (sizes and Izhikevich parameters from its config)."""

    network: str
    name: str
    spec: PopulationSpec | None  # None: a recorded population the config does not describe
    size: int
    topic: str | None = None  # the log topic that recorded its spikes

    @property
    def assemblies(self) -> list[str]:
        return self.spec.assembly_names if self.spec is not None else []


@dataclass(frozen=True)
class SpikeTrains:
    """The spikes of one recorded population: per spike its time (s, simulated) and neuron index."""

    population: Population
    times: np.ndarray  # float64 [S], seconds on ``clock``
    neurons: np.ndarray  # int64 [S], index within the population
    period_times: np.ndarray  # float64 [S], the loop time of the control period that logged the spike
    network_times: np.ndarray  # float64 [S], the spike on the network's own clock
    clock: str  # the clock of ``times``: LOOP_CLOCK or NETWORK_CLOCK

    @property
    def n_spikes(self) -> int:
        return int(self.times.size)

    def of_neuron(self, neuron: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(spike times, their periods' loop times, their network times) of one neuron, in time order."""
        mine = np.flatnonzero(self.neurons == neuron)
        order = mine[np.argsort(self.times[mine], kind="stable")]
        return self.times[order], self.period_times[order], self.network_times[order]


@dataclass(frozen=True)
class NetworkConfig:
    """A spiking network named by the run's controller config: where it sits and what it is."""

    name: str  # the network's own name (``differential_map``, ``cerebellum``)
    key: str  # its controller section (``controller``, ``controller.dm``, ``controller.cb``)
    section: Mapping[str, Any]  # that section (the DM's has ``cache_dir`` and ``babbling``)
    populations: dict[str, PopulationSpec]

    @property
    def is_dm(self) -> bool:
        """A differential map: trained by babbling, its weights in a DM checkpoint."""
        return "cache_dir" in self.section and "babbling" in self.section


@dataclass
class RunFolder:
    """Everything an export takes from one run folder, read and checked (:func:`read_run_folder`)."""

    path: Path
    config: dict[str, Any]
    config_text: str
    summary: dict[str, Any]
    summary_text: str
    started: datetime
    networks: list[NetworkConfig]
    populations: list[Population]
    spikes: list[SpikeTrains]
    log_complete: bool
    duration_s: float
    identifier: str  # uuid5 of the run's three files: the same run, the same identifier
    plane: Plane  # where the run's task plane lies in the world (its robot's)
    joint_names: list[str]
    log: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # the log's other topics, by topic
    notes: list[str] = field(default_factory=list)  # what the file's reader should know (clock, a cut-off log)

    @property
    def name(self) -> str:
        return self.path.name


def _runs_below(path: Path, depth: int = 3) -> list[str]:
    """Sub-folders (at most ``depth`` levels down) that hold a log: the phases of a paper experiment
    (``with_cb``, ``training/lap_00``, ``seed_0/radial/with_cb``) or the jobs of a sweep."""
    found: list[str] = []
    for level in range(1, depth + 1):
        found += [str(p.parent.relative_to(path)) for p in path.glob("/".join(["*"] * level + [rd.LOG]))]
    return sorted(found)


def check_run_folder(path: Path) -> None:
    """One line for a RUN_DIR that is not one run's folder (and, for a paper experiment, its phases)."""
    if not path.is_dir():
        raise ConfigError("RUN_DIR", str(path), f"not a folder; give a run folder (one holding {RUN_FILES})")
    missing = [name for name in (rd.CONFIG, rd.SUMMARY) if not (path / name).is_file()]
    if not (path / rd.LOG).is_file():
        below = _runs_below(path)
        if below:
            listed = ", ".join(below[:6]) + (f", … ({len(below)} in all)" if len(below) > 6 else "")
            raise ConfigError("RUN_DIR", str(path), "a paper experiment's or a sweep's folder, not one run: each of "
                              f"its phases or jobs is a run folder; export one of them ({listed})")
        if not missing:
            raise ConfigError("RUN_DIR", str(path), f"holds no {rd.LOG}: the spikes are read from a run's log "
                              "(a closed-loop run writes one unless log_mcap=false)")
    if missing:
        raise ConfigError("RUN_DIR", str(path), f"not a run folder: it has no {' and no '.join(missing)} "
                          f"(a run folder holds {RUN_FILES})")


def _read_config(path: Path) -> tuple[dict[str, Any], str]:
    try:
        text = path.read_text(encoding="utf-8")
        config = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise BadInputError(yaml_error_line(error, path)) from None
    except RecursionError:  # nesting a thousand deep: the parser's recursion, not the file's content
        raise FileFormatError(path, "is nested too deeply to be a run's config") from None
    except (OSError, UnicodeDecodeError) as error:
        raise FileFormatError(path, f"not readable ({type(error).__name__})") from None
    if not isinstance(config, dict) or not isinstance(config.get("controller"), dict):
        raise FileFormatError(path, "not a run's resolved config (a mapping with a controller section)")
    from cerebellum_lab.control.base import available_controllers, load_plugins

    load_plugins()
    name = config["controller"].get("name")
    if name not in available_controllers():
        raise FileFormatError(path, f"controller.name is {format_value(name)}; a run's controller is one of "
                                    f"{', '.join(available_controllers())}")
    seed = config.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < MAX_SEED:
        raise FileFormatError(path, f"seed is {format_value(seed)}; a run's config has an integer seed in [0, 2⁶³)")
    return config, text


def _started(path: Path, summary: dict[str, Any]) -> datetime:
    """When the run started (``provenance.started``), as NWB's session_start_time: a time with its offset."""
    text = (summary.get("provenance") or {}).get("started") if isinstance(summary.get("provenance"), dict) else None
    try:
        started = datetime.fromisoformat(str(text))
    except ValueError:
        started = None
    if started is None or started.tzinfo is None:
        raise FileFormatError(path, f"provenance.started is {text!r}; expected an ISO 8601 time with its UTC offset "
                              "(every summary.json written by this project has one)")
    return started


def _robot(config: Mapping[str, Any], path: Path) -> Any:
    """The run's robot, built from its config (its joints lay the networks out; its plane maps the log)."""
    from cerebellum_lab.robot.models import build_robot

    try:
        robot = build_robot(config["robot"])
    except KeyError as error:
        raise FileFormatError(path / rd.CONFIG, f"has no {error} (not a run's resolved config)") from None
    except (ConfigError, TypeError, ValueError) as error:
        raise FileFormatError(path / rd.CONFIG, str(error)) from None
    if robot.task_dim != 2:  # the NWB file's behaviour and trials are written in the task plane
        raise FileFormatError(path, f"is a run of a spatial arm (robot {config['robot'].get('name')}); the NWB export "
                              "writes the plane's paths and targets, not yet a 3-D task space")
    return robot


def networks_of(config: Mapping[str, Any], path: Path, robot: Callable[[], Any]) -> list[NetworkConfig]:
    """The spiking networks of the run's controller: its own ``network`` (controller=dm) and those of its
    sub-controllers (controller=dm_cb: ``dm`` and ``cb``); none for the classical controllers. Each is laid out
    for the joints of the run's ``robot()`` (built only when there is a network: ``network.dimensions``), and
    its section holds the network as laid out."""
    controller = config["controller"]
    sections: list[tuple[str, Mapping[str, Any]]] = [("controller", controller)]
    sections += [(f"controller.{k}", v) for k, v in controller.items() if isinstance(v, dict)]
    found: list[NetworkConfig] = []
    for key, section in sections:
        network = section.get("network")
        if not isinstance(network, dict) or not isinstance(network.get("populations"), dict):
            continue
        joints = robot().n_joints
        try:
            spec = network_spec_from_config(network, key=f"{key}.network", dimensions={"joints": joints})
        except KeyError as error:
            raise FileFormatError(path / rd.CONFIG, f"has no {error} (not a run's resolved config)") from None
        except (ConfigError, TypeError, ValueError) as error:
            raise FileFormatError(path / rd.CONFIG, str(error)) from None
        _check_export_size(spec, f"{key}.network", path)
        name = str(network.get("name") or key)
        section = {**section, "network": laid_out_config(network, spec)}
        found.append(NetworkConfig(name, key, section, dict(spec.populations)))
    return found


def _check_export_size(spec: NetworkSpec, key: str, path: Path) -> None:
    """Refuse a config whose network cannot be exported on this machine before anything is allocated: the
    export compiles the network (for its weights) and writes one NWB unit per neuron, so a crafted
    ``config.yaml`` with 10⁹ neurons would otherwise take tens of GB before it failed."""
    from cerebellum_lab.runtime.resources import machine_memory_bytes

    size = footprint(spec)
    needed = size.peak_bytes + size.neurons * BYTES_PER_UNIT
    if needed > machine_memory_bytes():
        biggest = max(spec.populations, key=lambda name: spec.populations[name].size)
        raise FileFormatError(path / rd.CONFIG, f"{key}.populations.{biggest}.assembly_size="
                              f"{spec.populations[biggest].assembly_size}: {size.neurons} neurons and {size.synapses} "
                              f"synapses need about {needed / 1e9:.3g} GB to export, more than this machine's memory "
                              f"({machine_memory_bytes() / 1e9:.3g} GB)")


def _population_of_topic(topic: str, networks: list[NetworkConfig]) -> tuple[NetworkConfig, str] | None:
    """The (network, population) a ``/<network>/<population>_spikes`` topic records (case-insensitive)."""
    match = _SPIKE_TOPIC.match(topic)
    if match is None:
        return None
    for network in networks:
        if network.name.lower() != match["network"].lower() and network.key.rpartition(".")[2] != match["network"]:
            continue
        for name in network.populations:
            if name.lower() == match["population"].lower():
                return network, name
    return None


def _spike_topics(log: Mapping[str, Mapping[str, np.ndarray]]) -> list[str]:
    """Topics decoded as spike rasters (per spike ``steps``, ``neurons`` and the ``message`` it came in)."""
    return sorted(t for t, fields in log.items() if {"steps", "neurons", "message"} <= set(fields))


def _file_digest(paths: list[Path]) -> str:
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode())
        with open(path, "rb") as f:
            for block in iter(lambda f=f: f.read(1 << 20), b""):
                digest.update(block)
    return digest.hexdigest()


def read_run_folder(path: Path) -> RunFolder:
    """Read and check everything an export needs from the run folder ``path`` (BadInputError if unfit)."""
    path = Path(path)
    check_run_folder(path)
    config, config_text = _read_config(path / rd.CONFIG)
    summary = read_json(path / rd.SUMMARY, "summary")
    if not isinstance(summary, dict):
        raise FileFormatError(path / rd.SUMMARY, "not a JSON object")
    summary_text = (path / rd.SUMMARY).read_text(encoding="utf-8")
    started = _started(path / rd.SUMMARY, summary)
    log_path = path / rd.LOG
    log, problem = {}, None
    try:
        log = read_run(log_path)
    except (ValueError, OSError) as error:  # the reader's "… is not an MCAP file", or an unreadable file
        text = (str(error).splitlines() or [""])[0].replace(str(log_path), "it")[:200]
        problem = f"cannot be read as an MCAP log ({type(error).__name__}: {text})"
    if problem is not None:  # raised outside the handler, so that the one line names the fault once
        raise FileFormatError(log_path, problem)
    if not log:
        raise FileFormatError(log_path, "holds no messages (damaged, or its run was killed before the first flush)")
    period = (config.get("robot") or {}).get("control_period")
    if isinstance(period, bool) or not isinstance(period, (int, float)) or not 0 < period < 1e3:
        raise FileFormatError(path / rd.CONFIG, f"robot.control_period is {period!r}; a run's config gives it in s")
    steps_per_period = int(round(float(period) / STEP_S))
    robot = cache(lambda: _robot(config, path))
    networks = networks_of(config, path, robot)
    populations = [Population(n.name, name, spec, spec.size) for n in networks for name, spec in n.populations.items()]
    spikes: list[SpikeTrains] = []
    notes: list[str] = []
    for topic in _spike_topics(log):
        fields = log[topic]
        steps, neurons, message = (np.asarray(fields[k], dtype=np.int64) for k in ("steps", "neurons", "message"))
        period_times = np.asarray(fields["t"], dtype=np.float64)[message]
        first = np.asarray(fields.get("first_step", np.zeros(len(fields["t"]))), dtype=np.int64)[message]
        network_times = (first + steps) * STEP_S
        clock = NETWORK_CLOCK if steps.size and int(steps.max()) >= steps_per_period else LOOP_CLOCK
        times = network_times if clock == NETWORK_CLOCK else period_times + steps * STEP_S
        if clock == NETWORK_CLOCK:
            notes.append(f"{topic}: its steps are the network's absolute steps (up to {int(steps.max())}, more than "
                         f"the {steps_per_period} of one period: a log from before first_step existed), so its spike "
                         "times are on the network's own clock; period_time holds each spike's control period")
        owner = _population_of_topic(topic, networks)
        if owner is None:  # a raster of a population the config does not name: sized by what it recorded
            size = int(neurons.max()) + 1 if neurons.size else 0
            population = Population("", topic, None, size, topic)
            populations.append(population)
            notes.append(f"{topic}: no population of the run's networks matches this topic; its size is the highest "
                         "neuron index recorded + 1")
        else:
            network, name = owner
            index = next(i for i, p in enumerate(populations) if p.network == network.name and p.name == name)
            population = Population(network.name, name, network.populations[name], populations[index].size, topic)
            populations[index] = population
            if neurons.size and int(neurons.max()) >= population.size:
                raise FileFormatError(log_path, f"{topic} has neuron index {int(neurons.max())}, but {name} of "
                                      f"{network.key}.network has {population.size} neurons (not this run's log?)")
        spikes.append(SpikeTrains(population, times, neurons, period_times, network_times, clock))
    if not populations:
        raise ConfigError("RUN_DIR", str(path), f"its controller {config['controller'].get('name')!r} has no spiking "
                          "network and its log no spikes: nothing to export (the spiking controllers are dm and dm_cb)")
    complete = is_complete(log_path)
    if not complete:
        notes.append(f"{rd.LOG} is cut off (its run was killed): the spikes up to its last flush are exported")
    ends = [float(np.max(fields["t"])) for fields in log.values() if len(fields["t"])]
    duration = max(ends) + float(period)
    identifier = str(uuid.uuid5(IDENTIFIER_NAMESPACE,
                                _file_digest([path / rd.CONFIG, path / rd.SUMMARY, log_path])))
    others = {topic: dict(fields) for topic, fields in log.items() if topic not in _spike_topics(log)}
    return RunFolder(path, config, config_text, summary, summary_text, started, networks, populations, spikes,
                     complete, duration, identifier, Plane.of(*robot().plane_frame()), list(robot().joint_names),
                     others, notes)


def describe_run(run: RunFolder) -> str:
    """One sentence on what the run was (NWB's session_description)."""
    s, c = run.summary, run.config
    task = s.get("task", (c.get("task") or {}).get("name", "?"))
    controller = s.get("controller", c["controller"].get("name", "?"))
    camera = (c.get("robot") or {}).get("camera") or {}
    delay = camera.get("delay_periods", camera.get("delay", "?"))  # `delay`: a run made before the rename
    return (f"cerebellum_lab closed-loop run: {task} task with controller {controller} (seed {c['seed']}, camera "
            f"delay {delay} control periods), simulated spiking networks "
            f"({', '.join(n.name for n in run.networks) or 'none'}); run folder {run.name}")

