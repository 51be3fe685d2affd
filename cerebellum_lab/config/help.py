"""``--help`` of the Hydra apps: the app's own header and only the groups a user picks from.

Hydra's default help starts with "<job> is powered by Hydra." and lists every group in its search path,
the ``schema/`` group of typed schemas included.  Each app stores its own ``hydra/help`` entry here, whose
text lists the YAML entries of the shipped groups (and of a ``--config-dir``, whose files are found the
same way by :func:`group_options`) and then Hydra's ``$CONFIG``, the composed config.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from hydra.core.config_store import ConfigStore

from cerebellum_lab.paths import CONFIG_DIR, user_presets_dir

#: The group under which the typed schemas are stored (config/schema.py): not a group a user picks from.
SCHEMA_GROUP = "schema"

#: Each app's help entry (``hydra/help/<name>``, selected in its primary config) and its header.
APP_HEADERS: dict[str, str] = {
    "cerebellum_lab": """cerebellum-lab: one closed-loop experiment (robot + task + controller), or a sweep with -m.

  cerebellum-lab task=radial controller=dm_cb seed=1
  cerebellum-lab experiment=paper/radial                # a paper experiment, all four conditions
  cerebellum-lab -m seed=0,1,2 hydra/launcher=joblib    # a sweep, one folder per job
Each run writes its folder under runs/<task>/<controller>/<time>/ (summary.json, log.mcap, figures).""",
    "cerebellum_lab_network": """cerebellum-lab-network: build a network from its YAML, drive it, print firing rates.

  cerebellum-lab-network                                   # the paper's cerebellum, 50 iterations
  cerebellum-lab-network network.populations.PC.bias=-60 iterations=20
Each run writes its folder under runs/network/<time>/ (summary.json, spikes.npz).""",
}
#: The groups each app's help lists (None: every user group).
APP_GROUPS: dict[str, tuple[str, ...] | None] = {"cerebellum_lab": None, "cerebellum_lab_network": ("network",)}


#: Sub-folders of a group that are groups of their own, selected for a part of the group's config
#: (``controller/cb=tuned``: a preset of dm_cb's cerebellum), not entries of the group.
PART_GROUPS: dict[str, tuple[str, ...]] = {"controller": ("cb",)}


def _roots(extra_dirs: Sequence[Path]) -> tuple[Path, ...]:
    """The folders the config search path reads entries from: the shipped configs, a user's ``--config-dir``,
    and the user's presets folder (a tuned preset a study wrote: ``controller/cb=tuned``)."""
    return (CONFIG_DIR, *extra_dirs, user_presets_dir())


def group_options(group: str, extra_dirs: Sequence[Path] = (), nested: bool = True) -> list[str]:
    """The YAML entries of a config group, also those of a user's ``--config-dir`` and presets folder; the
    schemas in the ConfigStore are not user choices.  ``nested``: entries of sub-folders too
    (``experiment=paper/radial``), except the part groups (:data:`PART_GROUPS`)."""
    options: set[str] = set()
    parts = PART_GROUPS.get(group, ())
    for root in _roots(extra_dirs):
        d = Path(root) / group
        if d.is_dir():
            found = d.rglob("*.yaml") if nested else d.glob("*.yaml")
            names = (p.relative_to(d).with_suffix("").as_posix() for p in found)
            options.update(n for n in names if n.split("/")[0] not in parts or "/" not in n)
    return sorted(options)


def user_groups(extra_dirs: Sequence[Path] = ()) -> list[str]:
    """Every group folder with YAML entries (``experiment/paper`` is its own group), less ``schema``."""
    groups: set[str] = set()
    for root in _roots(extra_dirs):
        for d in Path(root).rglob("*"):
            rel = d.relative_to(root).as_posix()
            if d.is_dir() and rel.split("/")[0] not in (SCHEMA_GROUP, "hydra") and any(d.glob("*.yaml")):
                groups.add(rel)
    return sorted(groups)


def help_text(header: str, groups: Sequence[str], extra_dirs: Sequence[Path] = ()) -> str:
    """The help template: header, the groups' entries, then Hydra's composed ``$CONFIG``.

    ``$`` is Hydra's template marker, so a literal dollar in the header is doubled."""
    lines = [header.replace("$", "$$").rstrip(), "", "== Config groups (group=entry) =="]
    lines += [f"{g}: {', '.join(group_options(g, extra_dirs, nested=False))}" for g in groups]
    lines += ["", "== Config (override any key: key=value; add one: +key=value) ==", "$CONFIG",
              "Hydra's own options: --hydra-help"]
    return "\n".join(lines)


def register_helps(extra_dirs: Sequence[Path] = ()) -> None:
    """Store ``hydra/help/<app>`` for every app; its primary config selects it with
    ``override hydra/help: <app>``.  Called again with a ``--config-dir`` to list its entries too."""
    for app, header in APP_HEADERS.items():
        groups = APP_GROUPS[app]
        chosen = list(groups) if groups is not None else user_groups(extra_dirs)
        node = {"app_name": app, "header": header, "footer": "",
                "template": help_text(header, chosen, extra_dirs)}
        ConfigStore.instance().store(group="hydra/help", name=app, node=node)
