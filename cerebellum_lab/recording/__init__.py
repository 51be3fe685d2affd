"""Run recording: an MCAP writer whose JSON-schema channels Foxglove opens, and readers for notebooks.

``McapRecorder`` writes a run (flushed so a killed run keeps its data); ``read_run`` loads it back,
complete or truncated, as numpy arrays per topic.
"""

from .mcap_reader import is_complete, read_metadata, read_run
from .mcap_writer import McapRecorder

__all__ = ["McapRecorder", "is_complete", "read_metadata", "read_run"]
