"""A real install: the wheel carries its configs, runs from an empty folder, and a user's --config-dir
overrides the shipped files; the typed schemas are not user choices but a user's file can extend them."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tests.conftest import REPO_ROOT

EXE_DIR = Path(sys.executable).parent
TINY = ["task=radial", "task.n_targets=2", "figures=false", "progress=false", "log_mcap=false"]


def _env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "PYTHONPATH")}


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv outside the repository with only the project's wheel installed in it.

    The wheel is built from a copy of the sources (the build writes build/ and *.egg-info next to them).
    The dependencies are taken from the test's own environment through a .pth file: installing numpy,
    numba and Pinocchio again would only test PyPI.  Its path entry is a plain directory, so the editable
    install's finder there is never activated, and ``cerebellum_lab`` can only come from the wheel."""
    root = tmp_path_factory.mktemp("install")
    src = root / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(REPO_ROOT / name, src / name)
    for package in ("cerebellum_lab", "hydra_plugins"):
        shutil.copytree(REPO_ROOT / package, src / package, ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip"]
    subprocess.run([*pip, "wheel", str(src), "--no-deps", "--no-build-isolation", "-q", "-w", str(root / "dist")],
                   check=True, capture_output=True, env=_env(), cwd=root)
    wheels = list((root / "dist").glob("cerebellum_lab-*.whl"))
    assert len(wheels) == 1
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([*pip, "--python", str(python), "install", "-q", "--no-deps", "--no-index", str(wheels[0])],
                   check=True, capture_output=True, env=_env())
    fresh = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                check=True, capture_output=True, text=True).stdout.strip())
    ours = Path(sysconfig.get_paths()["purelib"])
    # the path of the test's packages, then the non-editable start-up hooks they need (cmeel's for pin)
    hooks = [line for pth in sorted(ours.glob("*.pth")) if not pth.name.startswith("__editable__")
             for line in pth.read_text().splitlines() if line.startswith("import cmeel")]
    (fresh / "_test_dependencies.pth").write_text("\n".join([str(ours), *hooks]) + "\n")
    return venv


def test_the_wheel_runs_a_closed_loop_run_from_an_empty_folder(wheel_venv: Path, tmp_path: Path) -> None:
    where = subprocess.run([str(wheel_venv / "bin" / "python"), "-c",
                            "import cerebellum_lab; print(cerebellum_lab.__file__)"],
                           cwd=tmp_path, check=True, capture_output=True, text=True, env=_env()).stdout
    assert str(wheel_venv) in where  # the wheel's copy, not the checkout
    p = subprocess.run([str(wheel_venv / "bin" / "cerebellum-lab"), *TINY, "controller=jacobian"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300, env=_env())
    assert p.returncode == 0, p.stderr[-3000:]
    (run,) = (tmp_path / "runs" / "radial" / "jacobian").iterdir()
    summary = json.loads((run / "summary.json").read_text())
    assert summary["success_rate"] == 1.0 and len(summary["reaches"]) == 2 * 8  # 2 targets x 8 repetitions
    assert summary["provenance"]["version"] == "0.1.0"


def test_the_wheel_holds_the_license_the_layout_and_the_notebook(wheel_venv: Path) -> None:
    """pyproject.toml says MIT, and the README sends users to the Foxglove layout and the notebook: all three
    are in the wheel, and an installed package says where the two files are (cerebellum_lab.paths.SHARE_DIR)."""
    import zipfile

    [wheel] = (wheel_venv.parent / "dist").glob("cerebellum_lab-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), names
    assert "cerebellum_lab/share/foxglove/cerebellum_lab.json" in names
    assert "cerebellum_lab/share/foxglove/cerebellum_lab_3d.json" in names  # the spatial arm's layout
    assert "cerebellum_lab/configs/experiment/paper3d/radial.yaml" in names
    assert "cerebellum_lab/share/notebooks/paper_figures.ipynb" in names
    code = ("import json, cerebellum_lab.paths as p; layout = p.SHARE_DIR / 'foxglove' / 'cerebellum_lab.json'; "
            "notebook = p.SHARE_DIR / 'notebooks' / 'paper_figures.ipynb'; "
            "print(json.loads(layout.read_text())['layout'] is not None, json.loads(notebook.read_text())['nbformat'])")
    shown = subprocess.run([str(wheel_venv / "bin" / "python"), "-c", code], capture_output=True, text=True,
                           env=_env(), cwd=wheel_venv.parent, check=True).stdout.split()
    assert shown == ["True", "4"]


def test_a_users_config_dir_overrides_the_shipped_files(wheel_venv: Path, tmp_path: Path) -> None:
    mine = tmp_path / "my_configs" / "task"
    mine.mkdir(parents=True)
    shipped = (REPO_ROOT / "cerebellum_lab" / "configs" / "task" / "radial.yaml").read_text()
    (mine / "radial.yaml").write_text(shipped.replace("repetitions: 8 ", "repetitions: 1 "))
    p = subprocess.run([str(wheel_venv / "bin" / "cerebellum-lab"), "--config-dir", str(mine.parent), *TINY,
                        "controller=jacobian"], cwd=tmp_path, capture_output=True, text=True, timeout=300, env=_env())
    assert p.returncode == 0, p.stderr[-3000:]
    (run,) = (tmp_path / "runs" / "radial" / "jacobian").iterdir()
    assert len(json.loads((run / "summary.json").read_text())["reaches"]) == 2  # the user's 1 repetition


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(EXE_DIR / "cerebellum-lab"), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env=_env())


def test_help_lists_only_user_choices_under_the_apps_own_header(tmp_path: Path) -> None:
    p = _cli(["--help"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("cerebellum-lab: ")
    assert "powered by Hydra" not in p.stdout
    groups = dict(line.split(": ", 1) for line in p.stdout.split("== Config (")[0].splitlines()
                  if ": " in line and not line.startswith(("cerebellum-lab", " ")))
    assert groups["controller"].split(", ") == ["coarse", "coarse_smith", "dm", "dm3d", "dm_cb", "dm_cb3d", "dm_paper",
                                                "dm_paper3d", "jacobian", "smith"]
    assert "schema" not in " ".join(groups) and "schema" not in " ".join(groups.values())
    assert not list(tmp_path.iterdir())  # help runs nothing


def _extending_controller(folder: Path, extra: str = "") -> Path:
    (folder / "controller").mkdir(parents=True)
    (folder / "controller" / "mine.yaml").write_text(
        "defaults:\n  - /schema/controller/jacobian@_here_\n  - _self_\n\nname: jacobian\n" + extra)
    return folder


def test_a_users_file_can_extend_a_schema_and_is_typed_by_it(tmp_path: Path) -> None:
    good = _extending_controller(tmp_path / "good")
    p = _cli(["--config-dir", str(good), *TINY, "task.repetitions=1", "controller=mine"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert list((tmp_path / "runs" / "radial" / "jacobian").iterdir())  # runs are named by controller.name
    help_text = _cli(["--config-dir", str(good), "--help"], tmp_path).stdout
    assert ("controller: coarse, coarse_smith, dm, dm3d, dm_cb, dm_cb3d, dm_paper, dm_paper3d, jacobian, mine, smith"
            in help_text)
    bad = _extending_controller(tmp_path / "bad", "gian: 2\n")  # a key the schema does not have
    p = _cli(["--config-dir", str(bad), *TINY, "controller=mine"], tmp_path)
    assert p.returncode == 2 and "gian" in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_a_schema_is_not_a_choice_of_the_users_group(tmp_path: Path) -> None:
    p = _cli([*TINY, "controller=dm_schema"], tmp_path)
    assert p.returncode == 2 and "controller=dm_schema" in p.stderr
    p = _cli([*TINY, "controller=/schema/controller/jacobian"], tmp_path)
    assert p.returncode == 2
    assert not (tmp_path / "runs").exists()
