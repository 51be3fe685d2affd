"""The link frames a run logs every period: checked as arrays, refused frame by frame."""

import numpy as np
import pytest

from cerebellum_lab.recording.frames import frame_transforms

STAMP = {"sec": 1, "nsec": 5}


def _frames(n: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return [(f"link_{k}", f"link_{k + 1}", rng.normal(size=3), q[k]) for k in range(n)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_frame_is_written_with_its_own_numbers(seed):
    frames = _frames(7, seed)
    message = frame_transforms(STAMP, frames)["transforms"]
    assert len(message) == 7
    for (parent, child, t, q), m in zip(frames, message, strict=True):
        assert m["timestamp"] == STAMP and (m["parent_frame_id"], m["child_frame_id"]) == (parent, child)
        assert [m["translation"][c] for c in "xyz"] == [float(v) for v in t]  # the same floats, bit for bit
        assert [m["rotation"][c] for c in "xyzw"] == [float(v) for v in q]
        assert all(type(m["translation"][c]) is float for c in "xyz")  # JSON numbers, not numpy scalars


def test_lists_tuples_and_no_frames():
    assert frame_transforms(STAMP, [])["transforms"] == []
    (m,) = frame_transforms(STAMP, [("a", "b", [1, 2, 3], (0.0, 0.0, 0.0, 1.0))])["transforms"]
    assert m["translation"] == {"x": 1.0, "y": 2.0, "z": 3.0} and m["rotation"]["w"] == 1.0


@pytest.mark.parametrize(("translation", "rotation", "said"), [
    ([0.0, np.nan, 0.0], [0, 0, 0, 1.0], "translation of the frame b → c must be 3 finite numbers"),
    ([0.0, 0.0], [0, 0, 0, 1.0], "translation of the frame b → c must be 3 finite numbers"),
    ([0.0, 0.0, 0.0], [0, 0, 1.0], "rotation of the frame b → c must be 4 finite numbers"),
    ([0.0, 0.0, 0.0], [0, 0, np.inf, 1.0], "rotation of the frame b → c must be 4 finite numbers"),
    ([0.0, 0.0, 0.0], [0, 0, 0.5, 1.0], "rotation of b → c is not a unit quaternion"),
])
def test_a_bad_frame_is_refused_by_name(translation, rotation, said):
    frames = [("a", "b", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]), ("b", "c", translation, rotation)]
    with pytest.raises(ValueError, match=said):
        frame_transforms(STAMP, frames)


def test_the_first_bad_frame_is_the_one_named():
    """Frames are checked in order, each whole: a bad norm in the first is named before a NaN in the second."""
    frames = [("a", "b", [0.0, 0.0, 0.0], [0.0, 0.0, 0.5, 1.0]), ("b", "c", [np.nan, 0.0, 0.0], [0, 0, 0, 1.0])]
    with pytest.raises(ValueError, match="rotation of a → b is not a unit quaternion"):
        frame_transforms(STAMP, frames)
