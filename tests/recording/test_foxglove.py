"""The run log as Foxglove sees it: 3-D poses, /tf from Pinocchio, the URDF, compact spikes, the layout.

Short closed-loop runs (the UR3 with the cerebellum, spikes as JSON and as compact protobuf; the
planar 3-joint arm) are checked against outside numbers: the UR3's DH table, Foxglove's published
FrameTransforms schema, the URDF file itself, and the JSON form of the same spikes.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pinocchio as pin
import pytest
import yaml
from mcap.reader import make_reader

from cerebellum_lab.control import load_plugins
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.jobs.job_checks import check_recording
from cerebellum_lab.jobs.runner import run_experiment
from cerebellum_lab.recording import McapRecorder, read_attachments, read_run
from cerebellum_lab.recording import layout as fox_layout
from cerebellum_lab.recording.sdk_schemas import foxglove_json_schema
from cerebellum_lab.robot import ur3_urdf_path
from cerebellum_lab.robot.models import build_robot
from tests.experiments.conftest import make
from tests.robot.test_ur3 import dh_fk

load_plugins()

#: A dm_cb run of a few hundred periods: two 2-cm reaches, 8 s each at most, a 500-iteration DM.
SHORT_CB = ["controller=dm_cb", "task=radial", "task.n_targets=2", "task.repetitions=1", "task.radius=0.02",
            "task.timeout_s=8", "controller.dm.babbling.iterations=500", "controller.dm.babbling.checkpoint_every=500"]

#: foxglove-sdk schemas/jsonschema/FrameTransforms.json as Foxglove publishes it, less its descriptions.
PUBLISHED_FRAME_TRANSFORMS = {
    "title": "foxglove.FrameTransforms",
    "type": "object",
    "properties": {"transforms": {"type": "array", "items": {
        "title": "foxglove.FrameTransform",
        "type": "object",
        "properties": {
            "timestamp": {"type": "object", "title": "time", "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": {"title": "foxglove.Vector3", "type": "object", "properties": {
                "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
                "required": ["x", "y", "z"]},
            "rotation": {"title": "foxglove.Quaternion", "type": "object", "properties": {
                "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}},
                "required": ["x", "y", "z", "w"]},
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
    }}},
    "required": ["transforms"],
}


@pytest.fixture(scope="module")
def ur3_runs(tmp_path_factory) -> dict[str, Path]:
    """The same seed twice on the UR3 with the cerebellum: spikes as JSON and as compact protobuf."""
    root = tmp_path_factory.mktemp("ur3")
    out = {}
    for mode in ("json", "compact"):
        cfg = make(*SHORT_CB, f"controller.dm.cache_dir={root / 'cache'}", f"recording.spikes={mode}")
        run_experiment(cfg, root / mode)
        out[mode] = root / mode
    return out


@pytest.fixture(scope="module")
def planar_run(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("planar3") / "run"
    run_experiment(make("robot=planar3", "controller=jacobian", "task.center=[0.27,0.0]", "task.radius=0.04",
                        "task.repetitions=1", "task.n_targets=2"), folder)
    return folder


def _raw(path: Path, topic: str) -> list[tuple[Any, Any, Any]]:
    with open(path, "rb") as f:
        return list(make_reader(f).iter_messages(topics=[topic]))


def _compose(parents: np.ndarray, children: np.ndarray, translations: np.ndarray, rotations: np.ndarray,
             frame: str) -> np.ndarray:
    """World position of ``frame`` from one /tf message (quaternions x, y, z, w), composed by hand."""
    edges = {str(c): (str(p), t, q) for p, c, t, q in zip(parents, children, translations, rotations, strict=True)}
    T = pin.SE3.Identity()
    while frame != "world":
        parent, t, q = edges[frame]
        T = pin.SE3(pin.Quaternion(float(q[3]), float(q[0]), float(q[1]), float(q[2])).toRotationMatrix(), t) * T
        frame = parent
    return T.translation


def _robot(run: Path) -> Any:
    return build_robot(yaml.safe_load((run / "config.yaml").read_text())["robot"])


# --- /tf ---------------------------------------------------------------------------------------------------


def test_the_sdk_frame_transforms_schema_is_the_one_foxglove_publishes() -> None:
    schema = {k: v for k, v in foxglove_json_schema("FrameTransforms").items() if k != "$comment"}
    assert schema == PUBLISHED_FRAME_TRANSFORMS


def test_tf_messages_validate_against_the_sdk_frame_transforms_schema(ur3_runs) -> None:
    schema = foxglove_json_schema("FrameTransforms")
    validator = jsonschema.Draft202012Validator(schema)
    items = _raw(ur3_runs["json"] / "log.mcap", "/tf")
    joint_times = read_run(ur3_runs["json"] / "log.mcap")["/joint_states"]["t"]
    assert len(items) == len(joint_times) > 100  # one /tf per joint state, every control period
    for sch, channel, message in items:
        assert (sch.name, sch.encoding, channel.message_encoding) == ("foxglove.FrameTransforms", "jsonschema", "json")
        msg = json.loads(message.data)
        validator.validate(msg)
        stamp = msg["transforms"][0]["timestamp"]
        assert stamp["sec"] * 1_000_000_000 + stamp["nsec"] == message.log_time
    broken = json.loads(items[0][2].data)
    del broken["transforms"][0]["rotation"]
    with pytest.raises(jsonschema.ValidationError):
        validator.validate(broken)


def test_the_tool_frame_is_where_the_dh_table_puts_the_end_effector(ur3_runs) -> None:
    run = read_run(ur3_runs["json"] / "log.mcap")
    tf, joints, ee = run["/tf"], run["/joint_states"], run["/ee/true"]
    posture = yaml.safe_load((ur3_runs["json"] / "config.yaml").read_text())["robot"]["locked_posture_deg"]
    robot = _robot(ur3_runs["json"])
    world_from_base = np.diag([-1.0, -1.0, 1.0])  # the URDF's base is base_link turned 180° about z
    for k in np.linspace(0, len(tf["t"]) - 1, 25).astype(int):
        shoulder, elbow = joints["position"][k]
        q = np.radians([posture["shoulder_pan_joint"], 0.0, 0.0, posture["wrist_1_joint"],
                        posture["wrist_2_joint"], posture["wrist_3_joint"]])
        q[1], q[2] = shoulder, elbow
        tool = _compose(tf["parent"][k], tf["child"][k], tf["translation"][k], tf["rotation"][k], "tool0")
        np.testing.assert_allclose(tool, world_from_base @ dh_fk(q)[:3, 3], rtol=0, atol=1e-9)
        np.testing.assert_allclose(tool, robot.position_3d(joints["position"][k]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(tool, ee["xyz"][k], rtol=0, atol=1e-12)


def test_ee_true_is_the_3d_world_position_and_reads_back_in_the_plane(ur3_runs) -> None:
    run = read_run(ur3_runs["json"] / "log.mcap")
    robot = _robot(ur3_runs["json"])
    joints, ee = run["/joint_states"], run["/ee/true"]
    np.testing.assert_array_equal(ee["t"], joints["t"])
    world = np.array([robot.position_3d(q) for q in joints["position"]])
    np.testing.assert_allclose(ee["xyz"], world, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ee["xy"], np.array([robot.fk(q) for q in joints["position"]]), rtol=0, atol=1e-12)
    assert np.ptp(ee["xyz"][:, 2]) > 0.002 and np.all(np.abs(ee["xyz"][:, 1] - robot.plane_y) < 1e-12)
    assert set(ee["frame_id"]) == {"world"}
    for topic in ("/ee/camera", "/target"):  # plane points, in the same vertical plane of the world
        np.testing.assert_allclose(run[topic]["xyz"][:, 1], robot.plane_y, rtol=0, atol=1e-12)
        np.testing.assert_allclose(run[topic]["xyz"][:, [0, 2]], run[topic]["xy"], rtol=0, atol=1e-12)


def test_a_chain_arm_publishes_its_links_and_a_linkless_arm_nothing(planar_run, tmp_path) -> None:
    run = read_run(planar_run / "log.mcap")
    robot = _robot(planar_run)
    tf, joints = run["/tf"], run["/joint_states"]
    assert list(tf["child"][0]) == ["joint_1_link", "joint_2_link", "joint_3_link", "ee"]
    for k in range(0, len(tf["t"]), 50):
        ee = _compose(tf["parent"][k], tf["child"][k], tf["translation"][k], tf["rotation"][k], "ee")
        x, y = robot.fk(joints["position"][k])
        np.testing.assert_allclose(ee, [x, 0.0, y], rtol=0, atol=1e-12)  # plane y is world z, plane_y = 0
        np.testing.assert_allclose(ee, run["/ee/true"]["xyz"][k], rtol=0, atol=1e-12)
    assert "/robot_description" not in run and read_attachments(planar_run / "log.mcap") == {}
    with McapRecorder(tmp_path / "none.mcap") as rec:  # an arm without links: no frames, no topic, no error
        rec.transforms(0.0, [])
    assert read_run(tmp_path / "none.mcap") == {}


# --- the URDF ---------------------------------------------------------------------------------------------


def test_the_urdf_is_attached_and_on_robot_description_with_the_tf_edges(ur3_runs) -> None:
    path = ur3_runs["json"] / "log.mcap"
    urdf = ur3_urdf_path().read_text(encoding="utf-8")
    attachments = read_attachments(path)
    assert list(attachments.values()) == [urdf.encode()] and next(iter(attachments)).endswith(".urdf")
    [(schema, channel, message)] = _raw(path, "/robot_description")
    assert (schema.name, channel.message_encoding) == ("std_msgs/String", "json")  # what Foxglove's URDF layer reads
    assert json.loads(message.data) == {"data": urdf}
    joints = {(j.find("parent").get("link"), j.find("child").get("link")) for j in ET.fromstring(urdf).iter("joint")
              if j.find("parent") is not None}
    tf = read_run(path)["/tf"]
    assert set(zip(tf["parent"][0], tf["child"][0], strict=True)) == joints


# --- spikes -------------------------------------------------------------------------------------------------


def test_compact_spikes_read_back_as_the_json_ones(ur3_runs) -> None:
    json_run = read_run(ur3_runs["json"] / "log.mcap")["/cerebellum/dcn_spikes"]
    compact_run = read_run(ur3_runs["compact"] / "log.mcap")["/cerebellum/dcn_spikes"]
    assert json_run["steps"].size > 1000
    assert set(json_run) == set(compact_run)
    for key in json_run:
        np.testing.assert_array_equal(compact_run[key], json_run[key], err_msg=key)
    [(schema, channel, _), *_] = _raw(ur3_runs["compact"] / "log.mcap", "/cerebellum/dcn_spikes")
    assert (schema.name, schema.encoding, channel.message_encoding) == ("cerebellum_lab.SpikeBitmap", "protobuf",
                                                                         "protobuf")
    spike_bytes = {mode: sum(len(m.data) for _, _, m in _raw(ur3_runs[mode] / "log.mcap", "/cerebellum/dcn_spikes"))
                   for mode in ur3_runs}
    assert spike_bytes["compact"] < 0.2 * spike_bytes["json"]


def test_compact_spikes_round_trip_any_raster_as_a_set(tmp_path) -> None:
    rng = np.random.default_rng(1)
    logged = []
    with McapRecorder(tmp_path / "c.mcap", spikes="compact") as rec:
        for i in range(30):
            n = int(rng.integers(0, 40))
            codes = rng.choice(300 * 200, size=n, replace=False)  # neurons up to 299, steps up to 199
            steps, neurons = codes % 200, codes // 200
            rec.spikes("/s", i * 0.08, steps, neurons, first_step=10**9 + 300 * i)
            order = np.lexsort((neurons, steps))
            logged.append((steps[order], neurons[order]))
        with pytest.raises(ValueError, match="twice"):
            rec.spikes("/s", 3.0, np.array([4, 4]), np.array([7, 7]))
    sp = read_run(tmp_path / "c.mcap")["/s"]
    np.testing.assert_array_equal(sp["count"], [s.size for s, _ in logged])
    np.testing.assert_array_equal(sp["steps"], np.concatenate([s for s, _ in logged]))
    np.testing.assert_array_equal(sp["neurons"], np.concatenate([n for _, n in logged]))
    np.testing.assert_array_equal(sp["first_step"], 10**9 + 300 * np.arange(30))
    with McapRecorder(tmp_path / "off.mcap", spikes="off") as rec:
        rec.spikes("/s", 0.0, np.array([1]), np.array([2]))
    assert read_run(tmp_path / "off.mcap") == {}


def test_a_compact_log_written_by_the_hand_encoder_reads_back_as_it_did() -> None:
    """The compact channel is written and read through the protobuf library now (protowire.py is gone): a log
    the hand encoder wrote (tests/data, made with the code before the change) decodes to the same arrays."""
    data = Path(__file__).parents[1] / "data"
    run = read_run(data / "compact_spikes_before_protobuf.mcap")
    with np.load(data / "compact_spikes_before_protobuf.npz", allow_pickle=False) as before:
        assert {f"{topic}|{key}" for topic, fields in run.items() for key in fields} == set(before.files)
        for name in before.files:
            topic, key = name.split("|")
            np.testing.assert_array_equal(run[topic][key], before[name], err_msg=name)
    assert run["/cerebellum/dcn_spikes"]["steps"].size == 964


def test_the_compact_channel_is_the_protobuf_librarys_message_and_decodes_with_any_protobuf_tool(tmp_path) -> None:
    from google.protobuf import descriptor_pb2
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    from cerebellum_lab.recording import spikes as sp

    with McapRecorder(tmp_path / "c.mcap", spikes="compact") as rec:
        rec.spikes("/s", 1.25, np.array([0, 3, 3]), np.array([2, 0, 5]), first_step=100)
    files = {f.name for f in descriptor_pb2.FileDescriptorSet.FromString(sp.DESCRIPTOR_SET).file}
    assert files == {"google/protobuf/timestamp.proto", "cerebellum_lab/SpikeBitmap.proto"}
    with open(tmp_path / "c.mcap", "rb") as f:
        [(_, _, _, message)] = list(make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert (message.first_step, message.n_neurons, message.n_steps) == (100, 6, 4)
    assert (message.timestamp.seconds, message.timestamp.nanos) == (1, 250_000_000)
    decoded = sp.spikes_of(message)
    assert decoded["steps"].tolist() == [0, 3, 3] and decoded["neurons"].tolist() == [2, 0, 5]


def test_spike_steps_count_from_the_iteration_start(ur3_runs) -> None:
    sp = read_run(ur3_runs["json"] / "log.mcap")["/cerebellum/dcn_spikes"]
    assert sp["steps"].min() >= 0 and sp["steps"].max() < 80  # one 80-ms iteration of 1-ms steps
    assert np.all(np.diff(sp["first_step"]) >= 80)  # the network's absolute step advances by at least a window
    [(schema, _, _), *_] = _raw(ur3_runs["json"] / "log.mcap", "/cerebellum/dcn_spikes")
    assert "counted from the first step of the iteration" in json.loads(schema.data)["description"]


def test_an_unknown_spike_mode_is_refused_in_one_line() -> None:
    with pytest.raises(ConfigError) as err:
        check_recording({"recording": {"spikes": "binary"}})
    assert str(err.value) == "recording.spikes=binary: choose one of json, compact, off"
    with pytest.raises(ValueError):
        McapRecorder("/nonexistent/never.mcap", spikes="binary")


# --- the layout ------------------------------------------------------------------------------------------------


def _panel_ids(node: Any) -> set[str]:
    if isinstance(node, str):
        return {node}
    return _panel_ids(node["first"]) | _panel_ids(node["second"])


def _resolve(message: Any, path: str) -> Any:
    """The value(s) a Foxglove message path (``.field``, ``[k]``, ``[:]``) names in a JSON message."""
    for name, index in re.findall(r"\.([A-Za-z_]\w*)|\[([^\]]*)\]", path):
        if name:
            message = message[name]
        elif index == ":":
            assert isinstance(message, list)
        else:
            message = message[int(index)]
    return message


def _assert_every_path_names_a_number(log: Path, written: set[str], paths: list[str]) -> None:
    """Each Foxglove message path names a topic of the log and, in its last message, a number or a list."""
    for path in paths:
        topic, rest = re.match(r"(/[\w/]+)(.*)", path).groups()  # type: ignore[union-attr]
        assert topic in written, path
        value = _resolve(json.loads(_raw(log, topic)[-1][2].data), rest)
        assert isinstance(value, (int, float, list)) and not isinstance(value, bool), path


def test_the_layout_is_valid_json_and_names_what_the_run_writes(ur3_runs) -> None:
    text = fox_layout.LAYOUT_FILE.read_text(encoding="utf-8")
    layout = json.loads(text)
    assert text == fox_layout.layout_text()  # the committed file is the generator's
    panels = layout["configById"]
    assert _panel_ids(layout["layout"]) == set(panels)
    assert {p.split("!")[0] for p in panels} == {"3D", "Plot"}
    log = ur3_runs["json"] / "log.mcap"
    written = set(read_run(log))
    scene = panels["3D!arm"]
    assert set(scene["topics"]) <= written and "/tf" in written and scene["followTf"] == "world"
    paths = [p[key] for cfg in panels.values() for p in cfg.get("paths", []) for key in ("value", "xValuePath")
             if key in p]
    assert len(paths) >= 12
    _assert_every_path_names_a_number(log, written, paths)


def test_the_3d_layout_shows_the_arm_both_cameras_and_names_what_a_spatial_run_writes(tmp_path) -> None:
    """The spatial arm's layout (foxglove/cerebellum_lab_3d.json, issue 27): the committed file is the generator's;
    its 3-D view, its two Image panels (each view's calibration and the marker's pixel) and every plotted path
    name a topic and a field a dm_cb3d run on the stereo rig writes."""
    text = fox_layout.LAYOUT_3D_FILE.read_text(encoding="utf-8")
    assert text == fox_layout.layout_text(fox_layout.foxglove_layout_3d())
    layout = json.loads(text)
    panels = layout["configById"]
    assert _panel_ids(layout["layout"]) == set(panels)
    assert {p.split("!")[0] for p in panels} == {"3D", "Image", "Plot"}
    run_experiment(make("robot=ur3_spatial", "task=radial3d", "controller=dm_cb3d", "task.diagonals=false",
                        "task.timeout_s=2", "controller.dm.babbling.iterations=200",
                        f"controller.dm.cache_dir={tmp_path / 'cache'}", "recording.spikes=json"), tmp_path / "run")
    log = tmp_path / "run" / "log.mcap"
    written = set(read_run(log))
    assert set(panels["3D!arm"]["topics"]) <= written
    for view in ("left", "right"):
        mode = panels[f"Image!{view}"]["imageMode"]
        assert {mode["calibrationTopic"], *mode["annotations"]} <= written
    paths = [p["value"] for cfg in panels.values() for p in cfg.get("paths", [])]
    assert len(paths) >= 16
    _assert_every_path_names_a_number(log, written, paths)
