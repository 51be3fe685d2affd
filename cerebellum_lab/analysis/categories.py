"""How the categories of a swept key are ordered in the tables and figures: the control first.

A categorical sweep (``lesion=none,io,pc``, ``controller/cb=paper,lms``) compares its values with one of
them, the control; the study table and the aggregate figure put it first, the others after it by name.
"""

from __future__ import annotations

#: Category values put first, as the control of a categorical sweep (``lesion=none``, ``controller/cb=paper``).
CONTROLS = ("none", "paper", "hand", "false")

__all__ = ["CONTROLS"]
