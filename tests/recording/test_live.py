"""The live view: a Foxglove WebSocket client (subprotocol foxglove.sdk.v1) sees the log's topics as the recorder
writes them, the file stays byte for byte what it is without the view, and a bad host or port is one line."""

from __future__ import annotations

import asyncio
import json
import os
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import websockets  # the test extra's WebSocket client

from cerebellum_lab.recording import McapRecorder, Plane
from cerebellum_lab.recording.live import LiveView

SUBPROTOCOL = "foxglove.sdk.v1"
EXE = str(Path(sys.executable).parent / "cerebellum-lab")
URDF = "<robot name='arm'><link name='base'/></robot>"


def _write_start(recorder: McapRecorder) -> None:
    recorder.robot_description(URDF, name="arm.urdf")
    recorder.joint_state(0.0, ["shoulder", "elbow"], np.array([0.1, 0.2]), np.zeros(2))
    recorder.point("/ee/true", 0.0, [0.2, 0.3])


def _write_reach(recorder: McapRecorder, k: int) -> None:
    recorder.point("/ee/true", 0.08 * k, [0.2 + 0.001 * k, 0.3])
    recorder.plane_vector("/velocity/reference", 0.08 * k, [0.01, 0.0])


async def _watch(url: str, wanted: set[str], started: threading.Event, seconds: float = 20.0) -> dict:
    """Connect, collect the advertisements, subscribe to ``wanted``, then count the messages per topic."""
    seen: dict = {"advertised": {}, "messages": {}, "payloads": {}}
    async with websockets.connect(url, subprotocols=[SUBPROTOCOL]) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        by_subscription: dict[int, str] = {}
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.2)
            except asyncio.TimeoutError:
                if set(by_subscription.values()) >= wanted:
                    started.set()
                if started.is_set() and seen["messages"].get("/ee/true", 0) >= 20:
                    break
                continue
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "advertise":
                    for channel in message["channels"]:
                        seen["advertised"][channel["topic"]] = channel
                        if channel["topic"] in wanted and channel["topic"] not in by_subscription.values():
                            sub = len(by_subscription) + 1
                            by_subscription[sub] = channel["topic"]
                            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                                {"id": sub, "channelId": channel["id"]}]}))
                continue
            assert frame[0] == 1  # message data: opcode, subscription id (u32), log time (u64), payload
            sub, log_time = struct.unpack_from("<IQ", frame, 1)
            topic = by_subscription[sub]
            seen["messages"][topic] = seen["messages"].get(topic, 0) + 1
            seen["payloads"].setdefault(topic, []).append((log_time, bytes(frame[13:])))
    return seen


def test_a_foxglove_client_sees_the_topics_as_they_are_written(tmp_path) -> None:
    view = LiveView("127.0.0.1", 0)
    started = threading.Event()
    result: dict = {}
    try:
        recorder = McapRecorder(tmp_path / "log.mcap", plane=Plane.of([0, 0, 0], [1, 0, 0], [0, 0, 1]), live=view)
        _write_start(recorder)
        recorder.transforms(0.0, [("world", "base", np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))])
        wanted = {"/tf", "/joint_states", "/ee/true", "/robot_description"}
        client = threading.Thread(target=lambda: result.update(asyncio.run(_watch(view.url, wanted, started))))
        client.start()
        assert started.wait(20), "the client never subscribed"
        for k in range(1, 31):
            _write_reach(recorder, k)
            time.sleep(0.01)
        recorder.close()
        client.join(30)
    finally:
        view.close()
    assert {"/tf", "/joint_states", "/ee/true", "/robot_description"} <= set(result["advertised"])
    pose = result["advertised"]["/ee/true"]
    assert (pose["encoding"], pose["schemaName"], pose["schemaEncoding"]) == ("json", "foxglove.PoseInFrame",
                                                                               "jsonschema")
    assert result["messages"]["/ee/true"] >= 10
    # the URDF was logged before the client connected: it is sent again on subscribing (latched)
    assert result["payloads"]["/robot_description"][0][1] == json.dumps({"data": URDF}, separators=(",", ":")).encode()
    # the bytes on the wire are the file's, at the file's (simulated) log time
    from mcap.reader import make_reader

    with open(tmp_path / "log.mcap", "rb") as f:
        in_file = {(m.log_time, bytes(m.data)) for _, c, m in make_reader(f).iter_messages() if c.topic == "/ee/true"}
    assert set(result["payloads"]["/ee/true"]) <= in_file


def test_the_log_is_the_same_with_and_without_the_live_view(tmp_path) -> None:
    plane = Plane.of([0.1, 0.2, 0.0], [1, 0, 0], [0, 0, 1])
    view = LiveView("127.0.0.1", 0)
    try:
        for name, live in (("without.mcap", None), ("with.mcap", view)):
            with McapRecorder(tmp_path / name, plane=plane, live=live, metadata={"seed": 3}) as recorder:
                _write_start(recorder)
                for k in range(1, 200):
                    _write_reach(recorder, k)
    finally:
        view.close()
    assert (tmp_path / "with.mcap").read_bytes() == (tmp_path / "without.mcap").read_bytes()


def _run(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([EXE, "controller=jacobian", "task.n_targets=2", "task.repetitions=1", "progress=false",
                           "figures=false", *args], cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)


def test_a_run_with_live_prints_its_address_and_writes_the_same_log(tmp_path) -> None:
    live = _run(tmp_path, "live.enabled=true", "live.port=0", "hydra.run.dir=live")
    assert live.returncode == 0, live.stderr[-2000:]
    assert "live: Foxglove WebSocket at ws://127.0.0.1:" in live.stderr
    plain = _run(tmp_path, "hydra.run.dir=plain")
    assert plain.returncode == 0, plain.stderr[-2000:]
    assert (tmp_path / "live" / "log.mcap").read_bytes() == (tmp_path / "plain" / "log.mcap").read_bytes()


def test_a_port_in_use_is_refused_in_one_line_before_anything_is_written(tmp_path) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        refused = _run(tmp_path, "live.enabled=true", f"live.port={port}")
    lines = refused.stderr.strip().splitlines()
    assert refused.returncode == 2 and len(lines) == 1
    assert lines[0] == f"cerebellum-lab: error: live.port={port}: is in use; give another port, or 0 for any free one"
    host = _run(tmp_path, "live.enabled=true", "live.host=10.255.255.1")
    assert host.returncode == 2 and "live.host=10.255.255.1: cannot be bound" in host.stderr
    assert not (tmp_path / "runs").exists()
