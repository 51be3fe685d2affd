"""Run recording: an MCAP writer whose JSON-schema channels Foxglove opens (3-D poses, link frames,
the URDF), and readers for notebooks.

``McapRecorder`` writes a run (flushed so a killed run keeps its data); ``read_run`` loads it back,
complete or truncated, as numpy arrays per topic.
"""

from .frames import Plane
from .mcap_reader import is_complete, read_attachments, read_metadata, read_run
from .mcap_writer import McapRecorder
from .spikes import SPIKE_MODES

__all__ = ["SPIKE_MODES", "McapRecorder", "Plane", "is_complete", "read_attachments", "read_metadata", "read_run"]
