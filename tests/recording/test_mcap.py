"""Run recorder: round trip, truncated (killed) runs, MCAP validity, Foxglove schema conformance."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

from cerebellum_lab.recording import McapRecorder, is_complete, read_metadata, read_run
from cerebellum_lab.recording import schemas as sc

DT = 0.08  # one control iteration of simulated time


def _ns_time(t: float) -> float:
    """The time read_run must give back for a logged t: MCAP stores integer nanoseconds."""
    return round(t * 1e9) / 1e9


def _write_run(path: Path, n: int = 40) -> dict[str, Any]:
    """Log every kind of message over n iterations; return what was logged."""
    rng = np.random.default_rng(0)
    log: dict[str, Any] = {k: [] for k in ("t", "q", "qd", "tau", "ee", "tgt", "v2", "v6", "e", "k", "ok", "g")}
    log["spikes"] = []
    log["events"] = []
    with McapRecorder(path, flush_every_s=0.5, metadata={"config": "random_reach", "seed": 7}) as rec:
        for i in range(n):
            t = i * DT
            q, qd, tau = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
            ee, tgt = rng.normal(size=2), rng.normal(size=3)
            v2, v6 = rng.normal(size=2), rng.normal(size=6)
            e = rng.normal(size=2)
            steps = np.sort(rng.integers(0, 80, size=i % 7))
            neurons = rng.integers(0, 500, size=i % 7)
            rec.joint_state(t, ["shoulder", "elbow", "wrist"], q, qd, tau)
            rec.point("/ee/true", t, ee)
            rec.point("/target", t, tgt)
            rec.vector("/velocity/reference", t, v2)
            rec.vector("/velocity/command_joint", t, v6)
            rec.values("/controller/internals", t, {"e_pred": e, "k": i, "ok": i % 3 == 0, "g": 0.1 * i})
            rec.spikes("/cerebellum/spikes", t, steps, neurons)
            if i % 10 == 0:
                rec.event(t, f"reach {i // 10} start", level="warning" if i == 20 else "info")
                log["events"].append((t, f"reach {i // 10} start", 3 if i == 20 else 2))
            for key, val in zip(
                ("t", "q", "qd", "tau", "ee", "tgt", "v2", "v6", "e", "k", "ok", "g"),
                (t, q, qd, tau, ee, tgt, v2, v6, e, i, i % 3 == 0, 0.1 * i),
                strict=True,
            ):
                log[key].append(val)
            log["spikes"].append((steps, neurons))
    return log


def test_round_trip_gives_the_logged_numbers(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    log = _write_run(path)
    run = read_run(path)
    t = np.array([_ns_time(x) for x in log["t"]])
    assert set(run) == {
        "/joint_states",
        "/ee/true",
        "/target",
        "/velocity/reference",
        "/velocity/command_joint",
        "/controller/internals",
        "/cerebellum/spikes",
        "/events",
    }
    for topic in set(run) - {"/events"}:
        np.testing.assert_array_equal(run[topic]["t"], t)
        assert run[topic]["t"].dtype == np.float64
    np.testing.assert_allclose(run["/ee/true"]["t"], log["t"], rtol=0, atol=1e-9)

    js = run["/joint_states"]
    np.testing.assert_array_equal(js["position"], np.array(log["q"]))
    np.testing.assert_array_equal(js["velocity"], np.array(log["qd"]))
    np.testing.assert_array_equal(js["effort"], np.array(log["tau"]))
    assert js["name"].shape == (40, 3) and list(js["name"][0]) == ["shoulder", "elbow", "wrist"]

    ee = np.array(log["ee"])
    np.testing.assert_array_equal(run["/ee/true"]["xyz"], np.c_[ee, np.zeros(len(ee))])  # 2-D → z = 0
    np.testing.assert_array_equal(run["/target"]["xyz"], np.array(log["tgt"]))
    np.testing.assert_array_equal(run["/velocity/reference"]["values"], np.array(log["v2"]))
    np.testing.assert_array_equal(run["/velocity/reference"]["xyz"][:, 2], 0.0)
    np.testing.assert_array_equal(run["/velocity/command_joint"]["values"], np.array(log["v6"]))

    ci = run["/controller/internals"]
    np.testing.assert_array_equal(ci["e_pred"], np.array(log["e"]))
    np.testing.assert_array_equal(ci["k"], np.array(log["k"]))
    assert ci["k"].dtype == np.int64 and ci["ok"].dtype == bool
    np.testing.assert_array_equal(ci["ok"], np.array(log["ok"]))
    np.testing.assert_array_equal(ci["g"], np.array(log["g"]))

    sp = run["/cerebellum/spikes"]
    np.testing.assert_array_equal(sp["count"], [len(s) for s, _ in log["spikes"]])
    np.testing.assert_array_equal(sp["steps"], np.concatenate([s for s, _ in log["spikes"]]))
    np.testing.assert_array_equal(sp["neurons"], np.concatenate([n for _, n in log["spikes"]]))
    np.testing.assert_array_equal(sp["message"], np.repeat(np.arange(40), sp["count"]))

    ev = run["/events"]
    np.testing.assert_array_equal(ev["t"], [_ns_time(t) for t, _, _ in log["events"]])
    assert ev["text"].dtype.kind == "U"
    assert list(ev["text"]) == [txt for _, txt, _ in log["events"]]
    assert list(ev["level"]) == [lv for _, _, lv in log["events"]]

    assert read_metadata(path) == {"run": {"config": "random_reach", "seed": "7"}}


def test_reading_some_topics_gives_exactly_those(tmp_path: Path) -> None:
    """``read_run(path, topics=...)`` (the figures read /ee/true only): the same arrays as a full read for
    the topics asked, nothing else; the same for a file cut before its footer (the stream reader)."""
    path = tmp_path / "log.mcap"
    _write_run(path)
    everything = read_run(path)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: int(path.stat().st_size * 0.8)])
    for log, full in ((path, everything), (cut, read_run(cut))):
        some = read_run(log, topics=("/ee/true", "/cerebellum/spikes"))
        assert set(some) == {"/ee/true", "/cerebellum/spikes"}
        for topic, fields in some.items():
            assert set(fields) == set(full[topic])
            for name, values in fields.items():
                assert np.array_equal(values, full[topic][name]), (log.name, topic, name)
    assert len(everything) > 5 and len(everything["/ee/true"]["t"]) == 40
    assert read_run(path, topics=("/no/such/topic",)) == {}
    assert set(read_run(path, topics="/ee/true")) == set(read_run(cut, topics="/ee/true")) == {"/ee/true"}  # not "/ee"


def test_non_finite_values_are_valid_json_and_read_as_nan(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    with McapRecorder(path) as rec:
        rec.values("/c", 0.0, {"a": [1.0, np.nan], "b": np.inf})
    with open(path, "rb") as f:
        for _, _, msg in make_reader(f).iter_messages():
            json.loads(msg.data, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    run = read_run(path)
    assert run["/c"]["a"][0, 0] == 1.0 and np.isnan(run["/c"]["a"][0, 1]) and np.isnan(run["/c"]["b"][0])


def test_inconsistent_logging_is_refused(tmp_path: Path) -> None:
    with McapRecorder(tmp_path / "log.mcap") as rec:
        rec.values("/c", 0.0, {"a": 1.0})
        with pytest.raises(ValueError):
            rec.values("/c", 0.1, {"b": 1.0})
        rec.vector("/v", 0.0, [1.0, 2.0])
        with pytest.raises(ValueError):
            rec.vector("/v", 0.1, [1.0, 2.0, 3.0])
        with pytest.raises(ValueError):
            rec.point("/p", -1.0, [0.0, 0.0])
        with pytest.raises(ValueError):
            rec.event(0.0, "x", level="loud")


# --- killed runs ----------------------------------------------------------------------------------

_KILLED_WRITER = textwrap.dedent(
    """
    import os, sys
    from cerebellum_lab.recording import McapRecorder
    rec = McapRecorder(sys.argv[1], flush_every_s=1.0)
    for i in range(251):                     # 0 .. 20.0 s of simulated time
        t = i * 0.08
        rec.point("/ee/true", t, [t, 2 * t])
        rec.joint_state(t, ["s", "e"], [t, -t], [1.0, 2.0])
        rec.values("/controller/internals", t, {"e_pred": [t, t]})
        if i % 25 == 0:
            rec.event(t, f"tick {i}")
    os._exit(1)                              # killed: no close(), no finish(), no buffer flush
    """
)


def _check_prefix(run: dict[str, dict[str, np.ndarray]], t_last: float, min_until: float) -> None:
    ee = run["/ee/true"]
    k = len(ee["t"])
    assert ee["t"][-1] >= min_until
    assert ee["t"][-1] <= t_last + 1e-9
    expected_t = np.array([_ns_time(i * 0.08) for i in range(k)])
    np.testing.assert_array_equal(ee["t"], expected_t)  # a gap-free prefix, nothing corrupted
    np.testing.assert_array_equal(
        ee["xyz"],
        np.c_[expected_t * 0 + [i * 0.08 for i in range(k)], [2 * i * 0.08 for i in range(k)], np.zeros(k)],
    )
    js = run["/joint_states"]
    np.testing.assert_array_equal(js["position"][:, 0], [i * 0.08 for i in range(len(js["t"]))])


def test_killed_process_keeps_all_but_the_last_flush_interval(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    proc = subprocess.run([sys.executable, "-c", _KILLED_WRITER, str(path)], capture_output=True, timeout=60)
    assert proc.returncode == 1, proc.stderr.decode()
    assert not is_complete(path)
    with open(path, "rb") as f, pytest.raises(Exception):  # noqa: B017 - no footer: any mcap error
        make_reader(f).get_summary()
    run = read_run(path)
    _check_prefix(run, t_last=20.0, min_until=20.0 - 2.0)
    assert run["/events"]["text"][0] == "tick 0"


def test_every_cut_of_a_finished_file_reads_as_a_clean_prefix(tmp_path: Path) -> None:
    """Cut the finished file at many byte lengths (kills at arbitrary moments): never an error,
    always a gap-free prefix, and longer prefixes never give less data."""
    path = tmp_path / "log.mcap"
    with McapRecorder(path, flush_every_s=1.0) as rec:
        for i in range(251):
            t = i * 0.08
            rec.point("/ee/true", t, [t, 2 * t])
            rec.joint_state(t, ["s", "e"], [t, -t], [1.0, 2.0])
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    last_n = 0
    for length in np.linspace(len(data) // 2, len(data) - 1, 60).astype(int):
        cut.write_bytes(data[:length])
        run = read_run(cut)
        n = len(run["/ee/true"]["t"])
        assert n >= last_n
        last_n = n
        _check_prefix(run, t_last=20.0, min_until=0.0)
    # the last cut (footer missing one byte) still has everything up to the end
    assert last_n == 251


# --- validity and schemas --------------------------------------------------------------------------


def _check(instance: Any, schema: dict[str, Any], where: str = "$") -> None:
    """Tiny JSON-schema check: type, required, properties, items, oneOf-const, minimum/maximum."""
    types = {"object": dict, "array": list, "string": str, "boolean": bool}
    kind = schema.get("type")
    if kind == "number":
        assert isinstance(instance, (int, float)) and not isinstance(instance, bool), where
    elif kind == "integer":
        assert isinstance(instance, int) and not isinstance(instance, bool), where
    elif kind is not None:
        assert isinstance(instance, types[kind]), f"{where}: {instance!r} is not {kind}"
    if "minimum" in schema:
        assert instance >= schema["minimum"], where
    if "maximum" in schema:
        assert instance <= schema["maximum"], where
    if "oneOf" in schema:
        assert instance in [alt["const"] for alt in schema["oneOf"]], where
    for key in schema.get("required", []):
        assert key in instance, f"{where}: required {key!r} missing"
    for key, sub in schema.get("properties", {}).items():
        if isinstance(instance, dict) and key in instance:
            _check(instance[key], sub, f"{where}.{key}")
    if kind == "array" and "items" in schema:
        for i, item in enumerate(instance):
            _check(item, schema["items"], f"{where}[{i}]")


EXPECTED_SCHEMA = {
    "/joint_states": "foxglove.JointStates",
    "/ee/true": "foxglove.PoseInFrame",
    "/target": "foxglove.PoseInFrame",
    "/velocity/reference": "foxglove.Vector3",
    "/velocity/command_joint": "cerebellum_lab.VectorN",
    "/controller/internals": "cerebellum_lab.values.controller.internals",
    "/cerebellum/spikes": "cerebellum_lab.SpikeRaster",
    "/events": "foxglove.Log",
}


def test_closed_file_is_valid_indexed_mcap_with_foxglove_schemas(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    _write_run(path)
    assert is_complete(path)
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes and summary.statistics is not None
        assert summary.statistics.message_count == 7 * 40 + 4
        assert len(summary.chunk_indexes) > 1  # flushed (chunk closed) during the run, not only at the end
        seen: set[str] = set()
        for schema, channel, message in reader.iter_messages():
            assert schema is not None and channel.message_encoding == "json" and schema.encoding == "jsonschema"
            assert schema.name == EXPECTED_SCHEMA[channel.topic]
            schema_dict = json.loads(schema.data)
            assert schema_dict["title"] == schema.name
            if schema.name.startswith("foxglove."):
                # the text written is Foxglove's published schema, required fields included
                assert schema_dict == sc.SCHEMAS[schema.name]
                assert schema_dict["required"]
            msg = json.loads(message.data)
            _check(msg, schema_dict)
            if "timestamp" in schema_dict["properties"]:
                ts = msg["timestamp"]
                assert ts["sec"] * 1_000_000_000 + ts["nsec"] == message.log_time == message.publish_time
            seen.add(channel.topic)
        assert seen == set(EXPECTED_SCHEMA)
    # the streaming reader also reaches the footer cleanly (the whole file is well formed)
    with open(path, "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)
    assert type(records[-1]).__name__ == "Footer"


def test_foxglove_required_fields_as_published() -> None:
    """Guards against editing the copied schemas: Foxglove's required lists."""
    assert sc.LOG["required"] == ["timestamp", "level", "message", "name", "file", "line"]
    assert [a["const"] for a in sc.LOG["properties"]["level"]["oneOf"]] == [0, 1, 2, 3, 4, 5]
    assert sc.POSE_IN_FRAME["required"] == ["timestamp", "frame_id", "pose"]
    assert sc.JOINT_STATES["required"] == ["timestamp", "joints"]
    assert sc.JOINT_STATES["properties"]["joints"]["items"]["required"] == ["name"]
    assert sc.VECTOR3["required"] == ["x", "y", "z"]


def test_checker_rejects_a_broken_message() -> None:
    """The schema check above is not vacuous."""
    good = {
        "timestamp": {"sec": 1, "nsec": 2},
        "level": 2,
        "message": "m",
        "name": "n",
        "file": "",
        "line": 0,
    }
    _check(good, sc.LOG)
    for bad in (
        {k: v for k, v in good.items() if k != "file"},
        {**good, "level": 9},
        {**good, "timestamp": {"sec": 1, "nsec": 10**9}},
        {**good, "line": "0"},
    ):
        with pytest.raises(AssertionError):
            _check(bad, sc.LOG)


def test_exception_inside_with_leaves_a_finished_file(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    with pytest.raises(RuntimeError, match="boom"), McapRecorder(path) as rec:
        for i in range(30):
            rec.point("/ee/true", i * DT, [i, i])
        raise RuntimeError("boom")
    assert rec.closed
    rec.close()  # idempotent
    assert is_complete(path)
    with open(path, "rb") as f:
        summary = make_reader(f, validate_crcs=True).get_summary()
    assert summary is not None and summary.statistics.message_count == 30
    assert len(read_run(path)["/ee/true"]["t"]) == 30
    with pytest.raises(RuntimeError):
        rec.point("/ee/true", 99.0, [0, 0])


def test_flush_closes_chunks_by_simulated_time(tmp_path: Path) -> None:
    """Small data, big default chunk size: chunks must still close every ~flush_every_s."""
    path = tmp_path / "log.mcap"
    with McapRecorder(path, flush_every_s=1.0) as rec:
        for i in range(126):  # 0 .. 10 s
            rec.point("/ee/true", i * DT, [0.0, 0.0])
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert 9 <= len(chunks) <= 12
    spans = [(c.message_end_time - c.message_start_time) / 1e9 for c in chunks]
    assert max(spans) <= 1.0 + 1e-9


@pytest.mark.skipif(os.name != "posix", reason="file size on disk before close")
def test_data_reaches_the_file_before_close(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    rec = McapRecorder(path, flush_every_s=1.0)
    try:
        for i in range(40):
            rec.point("/ee/true", i * DT, [i, 0.0])
        run = read_run(path)  # read while the recorder is still open
        assert run["/ee/true"]["t"][-1] >= 40 * DT - 1.0 - DT
    finally:
        rec.close()


def test_empty_and_foreign_files(tmp_path: Path) -> None:
    empty = tmp_path / "empty.mcap"  # killed before the header reached the disk
    empty.write_bytes(b"")
    assert read_run(empty) == {}
    with McapRecorder(tmp_path / "none.mcap"):
        pass
    assert read_run(tmp_path / "none.mcap") == {}
    foreign = tmp_path / "foreign.mcap"
    foreign.write_text("definitely not an MCAP file")
    with pytest.raises(ValueError, match="not an MCAP"):
        read_run(foreign)


@pytest.mark.parametrize(("end", "seconds"), [("first", 1.0), ("last", 1.0), ("first", 0.0), ("last", 2.4),
                                              ("first", 100.0)])
def test_a_window_reads_the_messages_of_its_seconds_complete_or_cut(tmp_path: Path, end: str, seconds: float) -> None:
    """``read_run(window=…)`` gives the messages of the first or last seconds, as a cut of the whole read does
    (both ends inclusive, in the log's nanoseconds), from the index of a complete log and from a killed one."""
    path = tmp_path / "log.mcap"
    _write_run(path, n=60)
    whole = read_run(path, topics=("/cerebellum/spikes", "/ee/true"))
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:-1])  # the footer's last byte missing: no index, read as a stream
    for log in (path, cut):
        got = read_run(log, topics=("/cerebellum/spikes", "/ee/true"), window=(end, seconds))
        for topic in ("/ee/true", "/cerebellum/spikes"):
            t_all = np.round(whole["/ee/true"]["t"] * 1e9).astype(np.int64)
            lo, hi = (t_all[0], t_all[0] + round(seconds * 1e9)) if end == "first" else \
                (t_all[-1] - round(seconds * 1e9), t_all[-1])
            t = np.round(whole[topic]["t"] * 1e9).astype(np.int64)
            keep = (t >= lo) & (t <= hi)
            assert np.array_equal(got[topic]["t"], whole[topic]["t"][keep]), (log.name, topic)
        messages = np.round(got["/ee/true"]["t"] * 1e9).astype(np.int64)
        assert len(messages) == min(60, int(round(seconds / DT)) + 1)
        # the spikes of exactly those messages, message by message
        sent = whole["/cerebellum/spikes"]
        kept_t = np.round(sent["t"][sent["message"]] * 1e9).astype(np.int64)  # each spike's message time
        inside = (kept_t >= messages.min()) & (kept_t <= messages.max())
        assert inside.any() == (seconds > 0)  # the first message has no spikes
        assert np.array_equal(got["/cerebellum/spikes"]["neurons"], sent["neurons"][inside])


def test_a_window_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "log.mcap"
    _write_run(path, n=3)
    for bad in (("middle", 1.0), ("first", -1.0), ("last", float("nan")), ("first", float("inf")), ("first", "1s"),
                ("first",), "last", ("last", None)):
        with pytest.raises(ValueError, match="window must be"):
            read_run(path, window=bad)


def test_a_task_plane_velocity_is_a_world_frame_vector_read_back_in_the_plane(tmp_path) -> None:
    """/velocity/reference and /velocity/camera used to carry the plane's coordinates in x and y, so a plane
    y (the UR3's world z) showed as a world y in Foxglove. Now they are world vectors, as the poses."""
    from cerebellum_lab.recording.frames import Plane

    plane = Plane.of([0.1, -0.2, 0.3], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])  # the UR3's: world x–z
    with McapRecorder(tmp_path / "v.mcap", plane=plane) as rec:
        rec.plane_vector("/velocity/reference", 0.0, [0.01, -0.02])
        rec.plane_vector("/velocity/reference", 0.08, [0.0, 0.005])
    reference = read_run(tmp_path / "v.mcap")["/velocity/reference"]
    np.testing.assert_allclose(reference["xyz"], [[0.01, 0.0, -0.02], [0.0, 0.0, 0.005]])  # no offset: a vector
    np.testing.assert_allclose(reference["values"], [[0.01, -0.02], [0.0, 0.005]])
    tilted = Plane.of([0, 0, 0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0])
    with McapRecorder(tmp_path / "t.mcap", plane=tilted) as rec:
        rec.plane_vector("/velocity/camera", 0.0, [1.0, 2.0])
    camera = read_run(tmp_path / "t.mcap")["/velocity/camera"]
    np.testing.assert_allclose(camera["xyz"], [[0.6, 0.8, 2.0]])
    np.testing.assert_allclose(camera["values"], [[1.0, 2.0]])
