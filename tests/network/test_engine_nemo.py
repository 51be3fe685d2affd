"""The engine against NeMo itself: the shared reference cases must replay bit for bit.

The cases (``tests/data/nemo/*.npz``, copied from ``shared/reference/nemo/``) hold NeMo 0.7.2's own
output; the replay reads only their inputs. Also: the replay CLI's file and exit codes, and the
delay-64 rule (NeMo's defect of delivering nothing when the largest delay is 64 is deliberately not copied).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cerebellum_lab.apps.replay import main
from cerebellum_lab.network.nemo_replay import EXPECTED_KEYS, INPUT_KEYS, replay_case

CASE_DIR = Path(__file__).parents[1] / "data" / "nemo"
CASES = ("izh2003", "dm_symmetric")


def _case_path(name: str) -> Path:
    path = CASE_DIR / f"{name}.npz"
    assert path.is_file(), f"NeMo reference case {path} is missing from the repository"
    return path


def _inputs(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {key: npz[key] for key in INPUT_KEYS}


def _expected(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {key: npz[key] for key in EXPECTED_KEYS}


@pytest.fixture(scope="module")
def replays() -> dict[str, tuple[dict, dict]]:
    """Each case replayed once (from its inputs only), with NeMo's expected outputs."""
    out = {}
    for name in CASES:
        path = CASE_DIR / f"{name}.npz"
        if path.is_file():
            out[name] = (replay_case(_inputs(path)), _expected(path))
    return out


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("key", EXPECTED_KEYS)
def test_case_identical_to_nemo(replays, name: str, key: str) -> None:
    _case_path(name)
    result, expected = replays[name]
    assert result[key].dtype == expected[key].dtype
    assert result[key].shape == expected[key].shape
    if key == "spikes" and not np.array_equal(result[key], expected[key]):
        got, want = result[key], expected[key]
        m = min(len(got), len(want))
        first = np.flatnonzero((got[:m] != want[:m]).any(axis=1))
        pytest.fail(f"{name}: spikes differ from NeMo; first difference at row {first[:1]} of {m}")
    assert np.array_equal(result[key], expected[key]), f"{name}: {key} differs from NeMo (bitwise)"


def test_case_spike_count_matches_readme(replays) -> None:
    for name, count in (("izh2003", 5038), ("dm_symmetric", 3722)):
        _case_path(name)
        assert replays[name][0]["spikes"].shape == (count, 2)


# --------------------------------------------------------------------------------------------------
# the CLI
# --------------------------------------------------------------------------------------------------


def _small_case(**overrides) -> dict[str, np.ndarray]:
    """Two neurons, one delay-3 synapse, neuron 0 forced at step 2; 12 steps."""
    n, t = 2, 12
    fstim = np.zeros((t, n), bool)
    fstim[2, 0] = True
    case = {
        "a": np.full(n, 0.02, np.float32),
        "b": np.full(n, 0.2, np.float32),
        "c": np.full(n, -65.0, np.float32),
        "d": np.full(n, 8.0, np.float32),
        "v0": np.full(n, -70.0, np.float32),
        "u0": np.full(n, -14.0, np.float32),
        "syn_source": np.array([0], np.int32),
        "syn_target": np.array([1], np.int32),
        "syn_delay": np.array([3], np.int32),
        "syn_weight": np.array([100.0], np.float32),
        "syn_plastic": np.array([False]),
        "stdp_prefire": np.zeros(0, np.float32),
        "stdp_postfire": np.zeros(0, np.float32),
        "stdp_bounds": np.zeros(4, np.float32),
        "istim": np.full((t, n), np.nan, np.float32),
        "fstim": fstim,
        "stdp_apply_step": np.zeros(0, np.int32),
        "stdp_apply_reward": np.zeros(0, np.float32),
    }
    case.update(overrides)
    return {k: v for k, v in case.items() if v is not None}


def test_cli_writes_the_result_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _case_path("dm_symmetric")
    out = tmp_path / "result.npz"
    assert main([str(path), "--out", str(out)]) == 0
    expected = _expected(path)
    said = capsys.readouterr().out.strip()  # one line saying what it did, with NeMo's own spike count
    assert said.endswith(f"wrote {out} (spikes, final_v, final_u, final_weight)")
    assert f" {len(expected['spikes'])} spikes;" in said and f"{len(expected['final_v'])} neurons" in said
    with np.load(out, allow_pickle=False) as npz:
        assert sorted(npz.files) == sorted(EXPECTED_KEYS)
        for key in EXPECTED_KEYS:
            assert np.array_equal(npz[key], expected[key]), key
    assert [p.name for p in tmp_path.iterdir()] == ["result.npz"]  # no temporary file left behind


def test_cli_never_reads_expected_keys(tmp_path: Path) -> None:
    """A case whose expected keys hold garbage (or are absent) replays the same."""
    case = _small_case()
    garbage = dict(case, spikes=np.array(["x"]), final_v=np.zeros(7), final_weight=np.zeros(0))
    for i, arrays in enumerate((case, garbage)):
        np.savez(tmp_path / f"case{i}.npz", **arrays)
        assert main([str(tmp_path / f"case{i}.npz"), "--out", str(tmp_path / f"out{i}.npz")]) == 0
    with np.load(tmp_path / "out0.npz") as a, np.load(tmp_path / "out1.npz") as b:
        for key in EXPECTED_KEYS:
            assert np.array_equal(a[key], b[key])
        assert a["spikes"].tolist() == [[2, 0], [5, 1]]


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ({"syn_delay": np.array([0], np.int32)}, "syn_delay"),
        ({"syn_delay": np.array([65], np.int32)}, "syn_delay"),
        ({"syn_weight": np.array([2048.0], np.float32)}, "syn_weight"),
        ({"syn_weight": np.array([-2048.0], np.float32)}, "syn_weight"),
        ({"syn_target": None}, "syn_target"),
        ({"istim": np.zeros((12, 3), np.float32)}, "istim"),
        ({"fstim": np.zeros((11, 2), bool)}, "fstim"),
        ({"a": np.zeros((2, 1), np.float32)}, "a"),
        ({"syn_source": np.array([5], np.int32)}, "syn_source"),
        ({"stdp_apply_step": np.array([12], np.int32), "stdp_apply_reward": np.array([1.0], np.float32)},
         "stdp_apply_step"),
    ],
)  # fmt: skip
def test_cli_bad_case_exits_2_and_keeps_output(tmp_path: Path, capsys, overrides, key: str) -> None:
    case_path = tmp_path / "bad.npz"
    np.savez(case_path, **_small_case(**overrides))
    out = tmp_path / "out.npz"
    out.write_bytes(b"previous result")
    assert main([str(case_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert repr(key) in err, err
    assert "Traceback" not in err
    assert out.read_bytes() == b"previous result"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npz", "out.npz"]


def test_cli_console_script_missing_file(tmp_path: Path) -> None:
    out = tmp_path / "out.npz"
    proc = subprocess.run(
        [sys.executable, "-m", "cerebellum_lab.apps.replay", str(tmp_path / "nope.npz"), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "nope.npz" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()


# --------------------------------------------------------------------------------------------------
# delay 64: the intended rule, not NeMo's defect
# --------------------------------------------------------------------------------------------------


def test_largest_delay_64_still_delivers() -> None:
    """Neuron 0 forced at step 0, one delay-64 synapse of weight 100: neuron 1 fires at step 64 only.

    (NeMo 0.7.2 would deliver nothing here, since its mask ``~(~0ULL << 64)`` is 0 on x86-64.)
    """
    t = 80
    fstim = np.zeros((t, 2), bool)
    fstim[0, 0] = True
    case = _small_case(syn_delay=np.array([64], np.int32), istim=np.full((t, 2), np.nan, np.float32), fstim=fstim)
    spikes = replay_case(case)["spikes"]
    assert spikes.tolist() == [[0, 0], [64, 1]]
