"""``export.*``: who made a run, where, and the subject, as the NWB export (:mod:`cerebellum_lab.export`)
records them for DANDI.

DANDI refuses a file without a subject (``nwbinspector --config dandi``: ``check_subject_exists``, its id,
species, sex and age are CRITICAL). Nothing in a run was recorded from an animal, so the defaults
(``configs/config.yaml``, ``export:``, each with its reason) describe the simulated model: NCBI Taxonomy's
"synthetic construct", sex "other", age 0. The subject id names the model (its DM network and the seed), so
the phases of one paper experiment, with and without the cerebellum, are sessions of one subject, as DANDI
groups them.

The keys are read from the run's own ``config.yaml``; a run made before they existed gets the package's
defaults (the same file, so there is one copy of them). ``cerebellum-lab-export --set export.KEY=VALUE``
replaces one for the file being written. Every value is checked here, so a bad one is one line naming its
key, before anything is written (a run checks them when it starts, :func:`check_export_settings`).
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import yaml

from cerebellum_lab.errors import ConfigError, escaped
from cerebellum_lab.paths import CONFIG_DIR

#: DANDI's forms (nwbinspector 0.7.2, checks/_nwbfile_metadata.py): a Latin binomial or an NCBI Taxonomy IRI.
SPECIES_FORM = re.compile(r"([A-Z][a-z]* [a-z]+)|(http://purl.obolibrary.org/obo/NCBITaxon_\d+)")
#: An ISO 8601 duration (P2Y, P90D, PT1H30M), or a range of two (P1D/P3D, P1D/), as NWB's age takes.
_N = r"\d+(\.\d+)?"
_DURATION = rf"P(?=\d|T\d)({_N}Y)?({_N}M)?({_N}W)?({_N}D)?(T(?=\d)({_N}H)?({_N}M)?({_N}S)?)?"
AGE_FORM = re.compile(rf"{_DURATION}(/({_DURATION})?)?")
#: NWB's sexes: male, female, other, unknown; C. elegans' (DANDI checks them per species).
SEXES = ("M", "F", "O", "U")
C_ELEGANS, C_ELEGANS_SEXES = ("Caenorhabditis elegans", "C. elegans"), ("XO", "XX")
#: Days per unit of an ISO 8601 duration, shortest and longest: nwbinspector measures a range's ends back from
#: the day it runs (a month 28–31 days, a year 365–366), so a range is accepted only if it increases on any day.
_DAYS = {"Y": (365.0, 366.0), "M": (28.0, 31.0), "W": (7.0, 7.0), "D": (1.0, 1.0)}
_HOURS = {"H": 1 / 24, "M": 1 / 1440, "S": 1 / 86400}
#: The longest text a metadata value may be (a pasted file is not a name).
MAX_TEXT = 1000
TEXT_KEYS = ("institution", "lab")
LIST_KEYS = ("experimenter", "keywords")
SUBJECT_KEYS = ("subject_id", "species", "sex", "age", "description")


@dataclass(frozen=True)
class ExportSettings:
    """The checked ``export.*`` of one run."""

    experimenter: tuple[str, ...]
    institution: str | None
    lab: str | None
    keywords: tuple[str, ...]
    subject_id: str | None  # None: named from the run's DM and seed (:meth:`subject_id_of`)
    species: str
    sex: str
    age: str
    subject_description: str

    def subject_id_of(self, dm_network: str, seed: int) -> str:
        """The id given, else one for the model every phase of a paper experiment shares: its DM (the network
        its seed builds, the DM alone and with the cerebellum alike) and the seed."""
        return self.subject_id if self.subject_id is not None else f"cerebellum-lab-{dm_network}-seed{seed}"


@cache
def default_export_section() -> dict[str, Any]:
    """``export:`` of the package's ``configs/config.yaml``: the defaults a run without the section gets."""
    text = (CONFIG_DIR / "config.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)["export"]


def _text(key: str, value: Any, nullable: bool) -> str | None:
    if value is None and nullable:
        return None
    if not isinstance(value, str) or not value.strip() or len(value) > MAX_TEXT:
        allowed = f"a non-empty text of at most {MAX_TEXT} characters" + (" or null" if nullable else "")
        raise ConfigError(key, value, f"must be {allowed}")
    # HDF5 stores UTF-8: no NUL and no lone surrogate; a name holds no other control character either
    bad = next((c for c in value if unicodedata.category(c) in ("Cc", "Cs") and c not in "\t\n"), None)
    if bad is not None:
        raise ConfigError(key, escaped(value), f"holds the control character {escaped(bad)} (a text in the NWB "
                          "file cannot)")
    return value


def _days(duration: str, longest: bool) -> float:
    """An ISO 8601 duration (AGE_FORM's) in days, with the shortest or the longest months and years."""
    date, _, time = duration[1:].partition("T")
    total = sum(float(n) * _DAYS[u][longest] for n, u in re.findall(r"(\d+(?:\.\d+)?)([YMWD])", date))
    return total + sum(float(n) * _HOURS[u] for n, u in re.findall(r"(\d+(?:\.\d+)?)([HMS])", time))


def _texts(key: str, value: Any) -> tuple[str, ...]:
    if not isinstance(value, (list, tuple)) or len(value) > 100:
        raise ConfigError(key, value, "must be a list of at most 100 texts, e.g. [\"Doe, Jane\"] ([] for none)")
    return tuple(_text(f"{key}[{i}]", item, nullable=False) or "" for i, item in enumerate(value))


def _unknown(key: str, section: Mapping[str, Any], known: tuple[str, ...]) -> None:
    extra = sorted((k for k in section if k not in known), key=str)
    if extra:
        raise ConfigError(f"{key}.{extra[0]}", section[extra[0]], f"not an export key; the keys are "
                          f"{', '.join(known)}")


def export_settings(section: Any) -> ExportSettings:
    """``export.*`` (the run's section over the package defaults), checked: ConfigError naming the key."""
    defaults = default_export_section()
    if section is None:
        section = {}
    if not isinstance(section, Mapping):
        raise ConfigError("export", section, "must be a mapping of export keys (configs/config.yaml, export:)")
    _unknown("export", section, (*LIST_KEYS, *TEXT_KEYS, "subject"))
    merged = {**defaults, **section}
    subject = merged.get("subject")
    if subject is None:
        subject = {}
    if not isinstance(subject, Mapping):
        raise ConfigError("export.subject", subject, f"must be a mapping of {', '.join(SUBJECT_KEYS)}")
    _unknown("export.subject", subject, SUBJECT_KEYS)
    subject = {**defaults["subject"], **subject}
    given_id = subject["subject_id"]  # an id typed as a number (subject_id=7) is the text "7"
    if isinstance(given_id, int) and not isinstance(given_id, bool):
        given_id = str(given_id)
    subject_id = _text("export.subject.subject_id", given_id, nullable=True)
    if subject_id is not None and "/" in subject_id:
        raise ConfigError("export.subject.subject_id", subject_id, "must not contain '/' (DANDI names a folder "
                          "after it)")
    species = _text("export.subject.species", subject["species"], nullable=False) or ""
    if not SPECIES_FORM.fullmatch(species):
        raise ConfigError("export.subject.species", species, "must be a Latin binomial ('Mus musculus') or an "
                          "NCBI Taxonomy IRI (http://purl.obolibrary.org/obo/NCBITaxon_<id>), as DANDI requires")
    sex = subject["sex"]
    sexes, named = (C_ELEGANS_SEXES, "XO (male), XX (hermaphrodite) for C. elegans") if species in C_ELEGANS \
        else (SEXES, f"{', '.join(SEXES)} (male, female, other, unknown)")
    if not isinstance(sex, str) or sex not in sexes:
        raise ConfigError("export.subject.sex", sex, f"choose one of {named}")
    age = _text("export.subject.age", subject["age"], nullable=False) or ""
    if not AGE_FORM.fullmatch(age):
        raise ConfigError("export.subject.age", age, "must be an ISO 8601 duration (P0D, P2Y, PT1H) or a range "
                          "of two (P1D/P3D)")
    lower, _, upper = age.partition("/")
    if upper and _days(lower, longest=True) >= _days(upper, longest=False):
        raise ConfigError("export.subject.age", age, "a range's lower end must be below its upper end (P1D/P3D)")
    return ExportSettings(
        experimenter=_texts("export.experimenter", merged["experimenter"]),
        institution=_text("export.institution", merged["institution"], nullable=True),
        lab=_text("export.lab", merged["lab"], nullable=True),
        keywords=_texts("export.keywords", merged["keywords"]),
        subject_id=subject_id, species=species, sex=str(sex), age=age,
        subject_description=_text("export.subject.description", subject["description"], nullable=False) or "",
    )


def check_export_settings(plain: Mapping[str, Any]) -> None:
    """A run's ``export.*``, checked when it starts: a bad value would otherwise surface only at export."""
    export_settings(plain.get("export"))


def with_overrides(section: Any, overrides: list[str]) -> dict[str, Any] | Any:
    """``section`` (checked by :func:`export_settings` afterwards) with each ``export.KEY=VALUE`` (``--set``;
    the value read as YAML) put in; a section that is not a mapping is given back for that check to refuse."""
    if not overrides or (section is not None and not isinstance(section, Mapping)):
        return section
    out: dict[str, Any] = dict(section) if isinstance(section, Mapping) else {}
    for item in overrides:
        key, sep, text = item.partition("=")
        parts = key.split(".")
        if not sep or parts[0] != "export" or len(parts) not in (2, 3) or not all(parts):
            raise ConfigError("--set", escaped(item), "must be export.KEY=VALUE or export.subject.KEY=VALUE")
        try:
            value = yaml.safe_load(text)
        except (yaml.YAMLError, RecursionError):
            raise ConfigError(key, escaped(text), "is not a YAML value") from None
        if len(parts) == 2:
            out[parts[1]] = value
        else:
            if parts[1] != "subject":
                raise ConfigError("--set", item, "only export.subject has keys of its own")
            subject = out.get("subject")
            if subject is not None and not isinstance(subject, Mapping):
                raise ConfigError("export.subject", subject, f"must be a mapping of {', '.join(SUBJECT_KEYS)}")
            out["subject"] = {**(dict(subject) if isinstance(subject, Mapping) else {}), parts[2]: value}
    return out


__all__ = ["ExportSettings", "check_export_settings", "default_export_section", "export_settings", "with_overrides"]
