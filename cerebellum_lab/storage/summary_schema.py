"""The JSON Schema of ``summary.json`` (``summary.schema.json`` beside this module), and its check.

The schema is the reference for what each field means, its unit and its sign; ``runs/README.md``
explains the folders around it.  Tools outside Python can validate a summary against the same file.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

SCHEMA_FILE = "summary.schema.json"


@cache
def summary_schema() -> dict[str, Any]:
    """The schema, read once from the package."""
    return json.loads(resources.files("cerebellum_lab.storage").joinpath(SCHEMA_FILE).read_text(encoding="utf-8"))


def _short(message: str, limit: int = 300) -> str:
    """jsonschema quotes the whole failing value; a trace of 400 points is not a readable message."""
    return message if len(message) <= limit else message[:limit] + " …"


def summary_problems(summary: Any) -> list[str]:
    """Every way ``summary`` breaks the schema, as ``<path>: <message>`` lines (empty: it is valid)."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(summary_schema())
    return [f"{'/'.join(str(p) for p in error.absolute_path) or '(top)'}: {_short(error.message)}"
            for error in sorted(validator.iter_errors(summary), key=lambda e: list(map(str, e.absolute_path)))]
