"""The paper job's DCN rasters: the first and last seconds of training, read from the logs' ends only.

The kept window is measured from the first (last) message that holds DCN spikes, so a log whose DCN are
silent at its start or end must give what a read of the whole log gives (compared here to that reference).
"""

import numpy as np
import pytest

from cerebellum_lab.jobs.paper_measures import dcn_rasters
from cerebellum_lab.recording import McapRecorder, read_run

TOPIC = "/cerebellum/dcn_spikes"
DT = 0.08


def _log(path, n: int, silent_start_s: float, silent_end_s: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    with McapRecorder(path, flush_every_s=1.0) as rec:
        for k in range(n):
            t = k * DT
            silent = t < silent_start_s or t > (n - 1) * DT - silent_end_s
            m = 0 if silent else int(rng.integers(0, 6))
            rec.spikes(TOPIC, t, np.sort(rng.integers(0, 80, m)), rng.integers(1184, 1200, m), first_step=100 * k)


def _whole_log_reference(folder, name: str, window_s: float = 4.0) -> dict[str, np.ndarray]:
    """The rasters as read from the whole log (the job's rule before it read only the ends)."""
    log = read_run(folder / "log.mcap", topics=(TOPIC,))[TOPIC]
    message_t = np.asarray(log["t"])[np.asarray(log["message"], dtype=int)]
    keep = message_t <= message_t.min() + window_s if name == "start" else message_t >= message_t.max() - window_s
    absolute = np.asarray(log["first_step"])[np.asarray(log["message"], dtype=int)] + np.asarray(log["steps"])
    return {f"{name}_t_s": message_t[keep], f"{name}_step": absolute[keep].astype(np.int64),
            f"{name}_neuron": np.asarray(log["neurons"])[keep].astype(np.int32)}


@pytest.mark.parametrize(("silent_start_s", "silent_end_s"), [(0.0, 0.0), (0.5, 0.3), (1.5, 0.0), (0.0, 2.5),
                                                              (6.0, 7.0)])
@pytest.mark.parametrize("seed", [0, 1])
def test_rasters_equal_a_read_of_the_whole_log(tmp_path, silent_start_s, silent_end_s, seed):
    first, last = tmp_path / "first", tmp_path / "last"
    first.mkdir()
    last.mkdir()
    _log(first / "log.mcap", 300, silent_start_s, silent_end_s, seed)
    _log(last / "log.mcap", 300, silent_start_s, silent_end_s, seed + 10)
    assert dcn_rasters(tmp_path, first, last) == "dcn_rasters.npz"
    with np.load(tmp_path / "dcn_rasters.npz", allow_pickle=False) as got:
        expected = {**_whole_log_reference(first, "start"), **_whole_log_reference(last, "end")}
        assert sorted(got.files) == sorted(expected)
        for key, value in expected.items():
            assert got[key].dtype == value.dtype and np.array_equal(got[key], value), key
        assert got["start_t_s"].size > 10 and got["end_t_s"].size > 10


def test_a_log_without_dcn_spikes_has_no_rasters(tmp_path):
    for name in ("first", "last"):
        (tmp_path / name).mkdir()
        _log(tmp_path / name / "log.mcap", 50, 100.0, 0.0, 0)
    assert dcn_rasters(tmp_path, tmp_path / "first", tmp_path / "last") is None
