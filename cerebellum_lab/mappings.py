"""Plain Python containers from any mapping/sequence tree (a composed DictConfig included), without OmegaConf."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any


def plain(node: Any) -> Any:
    """``node`` as nested dicts and lists of its values (a DictConfig's interpolations resolve on access)."""
    if isinstance(node, Mapping):
        return {k: plain(v) for k, v in node.items()}
    if isinstance(node, Sequence) and not isinstance(node, (str, bytes)):
        return [plain(v) for v in node]
    return node
