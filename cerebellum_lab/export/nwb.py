"""Write a run folder as one NWB 2 file (pynwb); see :mod:`cerebellum_lab.export` for why NWB.

What goes where:

=====================================  ======================================================================
NWB                                    from the run
=====================================  ======================================================================
``session_description``                one sentence: task, controller, seed, camera delay, networks, folder
``identifier``                         uuid5 of the SHA-256 of config.yaml, summary.json and log.mcap: the
                                       same run gives the same identifier, another run another
``session_start_time``                 ``summary.json`` → ``provenance.started`` (when the run began, UTC)
``session_id``                         the run folder's name
``experiment_description``             the summary's task/controller/seed line and the paper's title
``data_collection``                    the run's resolved ``config.yaml`` (YAML text)
``notes``                              the run's ``summary.json`` (provenance: git commit, versions, command),
                                       then what the export notes: a cut-off log, a clock, weights left out
``source_script``, ``was_generated_by``  this exporter, and the versions of cerebellum-lab and pynwb that
                                       wrote the file (the run's own are in ``notes``)
``subject``, ``experimenter``,          ``export.*`` (:mod:`cerebellum_lab.config.export_metadata`): by
``institution``, ``lab``, ``keywords``  default a subject that describes the simulated model, and none of
                                       the others
``units``                              one row per neuron of each exported population (``--populations``,
                                       :mod:`~.selection`; the log holds what ``recording.populations``
                                       recorded), silent ones included:
                                       ``spike_times`` (s of simulated time on the row's ``clock``: the
                                       loop's or the network's, see :mod:`~.run_folder`), ``population``,
                                       ``neuron`` (index within it), ``network``, ``spike_topic`` (the MCAP
                                       topic), per spike ``period_time`` (its control period's loop
                                       time) and ``network_time``, ``obs_intervals`` [0, end]
``processing/network/populations``     every population of every network: ``network``, ``population``,
                                       ``size``, ``assemblies``, ``assembly_size``, Izhikevich ``a, b, c, d``,
                                       ``v0``, ``bias``, ``recorded``, ``spike_topic``
``processing/network/projections``     per projection: ``network``, ``projection``, ``pre``, ``post``,
                                       ``synapses``, ``table`` (its weight table), ``source`` (the file)
                                       and ``source_sha256``
``processing/network/<net>__<proj>``   one table per projection: ``pre``, ``post`` (indices within the pre
                                       and post populations), ``weight`` (NeMo units), ``delay`` (1-ms
                                       steps), ``plastic``
``processing/behavior``, ``trials``    the arm's motion, the controllers' velocities, one trial per reach
                                       or contour lap (:mod:`~.behavior`)
=====================================  ======================================================================

The processing module of the model is named ``network``, not one of NWB's (``ecephys``, ``behavior``,
``misc``, …; nwbinspector suggests those): it holds the structure of a simulated network, which none of them
names. The file is written whole: to a temporary name in the target folder, then renamed into place.
"""

from __future__ import annotations

import random
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cerebellum_lab.config.export_metadata import ExportSettings
from cerebellum_lab.export.behavior import add_behavior, add_trials
from cerebellum_lab.export.run_folder import LOOP_CLOCK, STEP_S, RunFolder, describe_run
from cerebellum_lab.export.selection import Selected
from cerebellum_lab.export.weights import NetworkWeights
from cerebellum_lab.storage.atomic_files import write_with_atomic

PAPER = ("Zahra, Navarro-Alarcon & Tolu, \"Vision-Based Control for Robots by a Fully Spiking Neural System "
         "Relying on Cerebellar Predictive Learning\"")


@dataclass(frozen=True)
class ExportReport:
    """What was written, for the command's one line."""

    path: Path
    units: int
    spikes: int
    projections: int
    recorded: list[str]
    weights: list[NetworkWeights]
    behavior: list[str]
    trials: int


def _version(package: str) -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


@contextmanager
def _object_ids_of(run: RunFolder) -> Iterator[None]:
    """Every NWB object made inside gets an object id drawn from the run's identifier, not uuid4's entropy,
    so that two exports of one run are the same file byte for byte (hdmf draws each container's id from
    ``hdmf.container.uuid4`` when it is made; ids stay valid version-4 UUIDs, distinct within the file)."""
    import hdmf.container

    draw = random.Random(run.identifier)
    original = hdmf.container.uuid4
    hdmf.container.uuid4 = lambda: uuid.UUID(int=draw.getrandbits(128), version=4)
    try:
        yield
    finally:
        hdmf.container.uuid4 = original


def _subject(run: RunFolder, settings: ExportSettings):  # -> pynwb.file.Subject
    from pynwb.file import Subject

    dm = next((n.name for n in run.networks if n.is_dm), run.networks[0].name if run.networks else "model")
    return Subject(subject_id=settings.subject_id_of(dm, int(run.config["seed"])), species=settings.species,
                   sex=settings.sex, age=settings.age, description=settings.subject_description)


def _nwbfile(run: RunFolder, weights: list[NetworkWeights], settings: ExportSettings):  # -> pynwb.NWBFile
    from pynwb import NWBFile

    who = {"experimenter": list(settings.experimenter)} if settings.experimenter else {}
    where = {key: value for key, value in (("institution", settings.institution), ("lab", settings.lab),
                                            ("keywords", list(settings.keywords))) if value}

    head = f"{run.summary.get('task', '?')} task with {run.summary.get('controller', '?')}, seed {run.config['seed']}"
    robot = (run.config.get("robot") or {}).get("name", "robot")
    return NWBFile(
        session_description=describe_run(run),
        identifier=run.identifier,
        session_start_time=run.started,
        # the run's start, not the export's clock: the file is a function of the run folder alone
        file_create_date=[run.started],
        session_id=run.name,
        experiment_description=f"Simulated closed-loop control of an arm ({robot}; {head}), re-implementing {PAPER}. "
                               "No animal, no recording hardware: every spike is simulated (NeMo-exact "
                               "Izhikevich engine, 1-ms steps).",
        data_collection="The run's resolved config (config.yaml):\n" + run.config_text,
        notes="The run's summary.json (metrics and provenance):\n" + run.summary_text
              + "".join(f"\nExport note: {note}" for note in run.notes)
              + "".join(f"\nExport note: {w.network} weights not exported: {w.missing}" for w in weights if w.missing),
        source_script="cerebellum_lab.export (cerebellum-lab-export RUN_DIR --format nwb)",
        source_script_file_name="cerebellum_lab/export/nwb.py",
        was_generated_by=[["cerebellum-lab", _version("cerebellum-lab")], ["pynwb", _version("pynwb")]],
        subject=_subject(run, settings),
        **who,
        **where,
    )


def _compressed(data: np.ndarray):
    """A big column, gzip-compressed in the file (spike times of one unit repeat the same 1-ms grid)."""
    from hdmf.backends.hdf5 import H5DataIO

    return H5DataIO(data, compression="gzip", compression_opts=4, shuffle=True) if data.size > 4096 else data


def _add_units(nwb, run: RunFolder, selected: list[Selected]) -> tuple[int, int]:
    """The units table of the ``selected`` populations' neurons, built from whole arrays (pynwb's add_unit
    per row converts every spike one by one)."""
    from hdmf.common import ElementIdentifiers, VectorData, VectorIndex
    from pynwb.misc import Units

    rows: list[dict[str, object]] = []
    times: list[np.ndarray] = []
    periods: list[np.ndarray] = []
    network: list[np.ndarray] = []
    for chosen in selected:
        train = chosen.train
        population = train.population
        end = run.duration_s if train.clock == LOOP_CLOCK else float(train.times.max(initial=0.0)) + STEP_S
        for neuron in chosen.neurons.tolist():
            spike_times, period_times, network_times = train.of_neuron(neuron)
            times.append(spike_times)
            periods.append(period_times)
            network.append(network_times)
            rows.append({"population": population.name, "neuron": neuron, "network": population.network,
                         "spike_topic": population.topic or "", "clock": train.clock, "end": end,
                         "_name": f"{population.network}.{population.name}[{neuron}]"})
    ends = np.cumsum([t.size for t in times], dtype=np.int64)
    if not rows or not ends[-1]:  # a table of units without one spike is one nwbinspector cannot check
        return 0, 0
    spike_times = VectorData(name="spike_times", description="spike times (s) on the row's clock",
                             data=_compressed(np.concatenate(times).astype(np.float64)))
    period_time = VectorData(name="period_time", description="per spike, the loop time (s) of the control period "
                             "that logged it", data=_compressed(np.concatenate(periods).astype(np.float64)))
    network_time = VectorData(name="network_time", description="per spike, its time (s) on the network's own "
                              "clock", data=_compressed(np.concatenate(network).astype(np.float64)))
    obs = VectorData(name="obs_intervals", description="[0, end] on the row's clock",
                     data=np.array([[0.0, r["end"]] for r in rows], dtype=np.float64))
    text = {
        "population": "the population the neuron belongs to (a name of its network's config)",
        "neuron": "the neuron's index within its population (0-based, as the log numbers it)",
        "network": "the simulated network (differential_map, cerebellum)",
        "spike_topic": "the log.mcap topic the spikes were read from",
        "clock": "the clock of spike_times: 'loop' or 'network' (see the table's description)",
        "_name": "network.population[neuron]: the name Neo's NWBIO gives the unit's SpikeTrain",
    }
    columns = [spike_times, VectorIndex(name="spike_times_index", data=ends, target=spike_times),
               obs, VectorIndex(name="obs_intervals_index", data=np.arange(1, len(rows) + 1, dtype=np.int64),
                                target=obs)]
    for key, description in text.items():
        values = [r[key] for r in rows]
        columns.append(VectorData(name=key, description=description,
                                  data=np.array(values, dtype=np.int64) if key == "neuron" else values))
    columns += [period_time, VectorIndex(name="period_time_index", data=ends, target=period_time),
                network_time, VectorIndex(name="network_time_index", data=ends, target=network_time)]
    nwb.units = Units(
        name="units", id=ElementIdentifiers(name="id", data=np.arange(len(rows), dtype=np.int64)), columns=columns,
        colnames=["spike_times", "obs_intervals", *text, "period_time", "network_time"], resolution=STEP_S,
        description=(
            f"Simulated spikes (engine step {STEP_S * 1e3:g} ms): one row per neuron of each exported population "
            "(cerebellum-lab-export --populations; a subsample keeps its neurons' indices), silent neurons "
            "included. spike_times are seconds on the row's clock: 'loop' = the control loop's "
            "simulated time (t of the period + step); 'network' = the network's own simulated time (its absolute "
            "step; logs from before first_step existed), which runs ahead of the loop because each control period "
            "runs several network windows and only one is logged. Per spike, period_time gives its control "
            "period on the loop's clock and network_time its time on the network's. "
            "obs_intervals spans the run on the row's clock (to the end of the log, or of the last step with a "
            "spike)."))
    return len(rows), int(ends[-1])


def _table(name: str, description: str, columns: dict[str, tuple[str, object]]):
    from hdmf.common import DynamicTable, VectorData

    def data(v: object) -> object:
        return _compressed(v) if isinstance(v, np.ndarray) else v

    return DynamicTable(name=name, description=description,
                        columns=[VectorData(name=k, description=d, data=data(v)) for k, (d, v) in columns.items()])


def _add_network(nwb, run: RunFolder, weights: list[NetworkWeights]) -> int:
    if not run.populations:
        return 0
    module = nwb.create_processing_module(
        "network", "The simulated networks: every population's size and neuron parameters, and the final synaptic "
        "weights of each projection where the run's files hold them.")
    pops = run.populations

    def param(p, key: str) -> float:
        if p.spec is None:
            return float("nan")
        if key in "abcd":  # Izhikevich's; NaN for a population of another neuron model (a LIF's has none)
            return float(getattr(p.spec.neuron, key, float("nan")))
        return float(getattr(p.spec, key))

    module.add(_table("populations", "Populations of the run's networks (Izhikevich neurons, NeMo parameters).", {
        "network": ("the network", [p.network for p in pops]),
        "population": ("the population's name", [p.name for p in pops]),
        "size": ("number of neurons", np.array([p.size for p in pops], np.int64)),
        "assemblies": ("its named assemblies, in neuron order, comma-separated",
                       [",".join(p.assemblies) for p in pops]),
        "assembly_size": ("neurons per assembly",
                          np.array([p.spec.assembly_size if p.spec else p.size for p in pops], np.int64)),
        **{k: (f"Izhikevich {k}", np.array([param(p, k) for p in pops])) for k in "abcd"},
        "v0": ("initial membrane potential (mV)", np.array([param(p, "v0") for p in pops])),
        "bias": ("constant input current (NeMo units)", np.array([param(p, "bias") for p in pops])),
        "recorded": ("whether its spikes are in the units table", np.array([p.topic is not None for p in pops])),
        "spike_topic": ("the log.mcap topic of its spikes ('' if not recorded)", [p.topic or "" for p in pops]),
    }))
    projections = [p for w in weights for p in w.projections]
    if not projections:
        return 0
    tables = [f"{p.network}__{p.name}" for p in projections]
    sha = {w.network: w.source_sha256 or "" for w in weights}
    module.add(_table("projections", "Projections whose final weights are exported, one weight table each.", {
        "network": ("the network", [p.network for p in projections]),
        "projection": ("the projection's name in the network config", [p.name for p in projections]),
        "pre": ("the presynaptic population", [p.pre_population for p in projections]),
        "post": ("the postsynaptic population", [p.post_population for p in projections]),
        "synapses": ("number of synapses", np.array([p.size for p in projections], np.int64)),
        "table": ("the name of its weight table in this processing module", tables),
        "source": ("the file the weights were read from", [str(p.source) for p in projections]),
        "source_sha256": ("the SHA-256 of that file", [sha[p.network] for p in projections]),
    }))
    for projection, table in zip(projections, tables, strict=True):
        module.add(_table(table, f"Final synaptic weights of {projection.network}.{projection.name} "
                          f"({projection.pre_population} → {projection.post_population}), from {projection.source}.", {
            "pre": (f"presynaptic neuron, index within {projection.pre_population}", projection.pre),
            "post": (f"postsynaptic neuron, index within {projection.post_population}", projection.post),
            "weight": ("weight in NeMo units (the current one spike adds; negative: inhibitory)", projection.weight),
            "delay": ("conduction delay in 1-ms steps", projection.delay),
            "plastic": ("whether STDP may change it", projection.plastic),
        }))
    return len(projections)


def write_nwb(run: RunFolder, weights: list[NetworkWeights], out: Path, settings: ExportSettings,
              selected: list[Selected]) -> ExportReport:
    """Write ``run`` (the ``selected`` populations' units, the ``weights`` found for it, its behaviour and
    trials, the metadata of ``settings``) as an NWB file at ``out``, whole or not at all."""
    from pynwb import NWBHDF5IO

    with _object_ids_of(run):
        nwb = _nwbfile(run, weights, settings)
        units, spikes = _add_units(nwb, run, selected)
        projections = _add_network(nwb, run, weights)
        behavior = add_behavior(nwb, run.log, run.plane, run.joint_names)
        trials = add_trials(nwb, run.summary, run.plane)

    def write(temporary: Path) -> None:
        with NWBHDF5IO(str(temporary), "w") as io:
            io.write(nwb)

    write_with_atomic(out, write, suffix=".tmp.nwb")
    recorded = [_described(chosen) for chosen in selected]
    if selected and not units:  # every neuron chosen was silent in every logged window
        chosen = ", ".join(f"{c.neurons.size} of {c.train.population.name}" for c in selected)
        recorded = [f"none written: the neurons chosen ({chosen}) fired no spike in the log's windows, and a units "
                    "table without a spike is one nwbinspector cannot check"]
    elif not selected:
        recorded = ["none: the log holds no spikes (recording.spikes=off)"]
    return ExportReport(Path(out), units, spikes, projections, recorded, weights, behavior, trials)


def _described(chosen: Selected) -> str:
    population = chosen.train.population
    share = "" if chosen.neurons.size == population.size else f" {chosen.neurons.size} of {population.size}"
    return f"{population.name}{share} on the {chosen.train.clock} clock"
