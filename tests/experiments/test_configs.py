"""Every config group entry composes, typed schemas reject misspelled keys, validation names the key."""

import pytest
from hydra.errors import ConfigCompositionException
from omegaconf.errors import ConfigKeyError

from cerebellum_lab.apps.main import check_group_overrides, group_options
from cerebellum_lab.config.validate import ConfigError
from cerebellum_lab.jobs.preparation import prepared_run

#: The tasks that plan in 3-D (on robot=ur3_spatial), and the controllers for one space only (issue 27): the
#: planar-only ones are refused on the spatial arm, dm_paper3d (three ẋ assemblies) and dm_cb3d (a push-pull pair
#: per world axis) on a planar one.
SPATIAL_TASKS = ("radial3d", "random3d", "contour3d")
PLANAR_ONLY = ("coarse", "coarse_smith", "dm_cb", "dm", "dm_paper")
SPATIAL_ONLY = ("dm_paper3d", "dm3d", "dm_cb3d")


@pytest.mark.parametrize("task", group_options("task"))
@pytest.mark.parametrize("controller", group_options("controller"))
def test_every_task_and_controller_composes_and_builds(make_cfg, task, controller):
    """Each pair builds on the arm its task plans for, or is refused there in one line before the run."""
    from cerebellum_lab.jobs.runner import check_job

    spatial = task in SPATIAL_TASKS
    chosen = (f"task={task}", f"controller={controller}", *(["robot=ur3_spatial"] if spatial else []))
    cfg = make_cfg(*chosen)
    # dm_paper is the paper's map for the same controller (the DM alone): its name is dm
    names = {"dm_paper": "dm", "dm_paper3d": "dm", "dm3d": "dm", "dm_cb3d": "dm_cb"}
    assert cfg["task"]["name"] == task and cfg["controller"]["name"] == names.get(controller, controller)
    if controller in (PLANAR_ONLY if spatial else SPATIAL_ONLY):
        with pytest.raises(ConfigError) as refused:
            check_job(cfg)
        assert refused.value.key.startswith("controller")
        return
    check_job(cfg)
    # a map that babbles is prepared (trained) before it is built: a short babbling, as the build is what is tested
    short = {"controller": "controller.babbling.iterations=100", "dm": "controller.dm.babbling.iterations=100"}
    shortened = [v for k, v in short.items() if "babbling" in (cfg["controller"] if k == "controller"
                                                                 else cfg["controller"].get("dm") or {})]
    setup = prepared_run(make_cfg(*chosen, *shortened))
    assert setup.plan.goals


@pytest.mark.parametrize("experiment", group_options("experiment"))
def test_experiment_presets_compose(make_cfg, experiment):
    make_cfg(f"experiment={experiment}")


def test_smith_delay_follows_the_camera_delay(make_cfg):
    assert make_cfg("controller=smith", "robot.camera.delay_periods=4")["controller"]["delay_periods"] == 4


def test_misspelled_key_is_rejected_by_the_schema(make_cfg):
    with pytest.raises((ConfigCompositionException, ConfigKeyError)):
        make_cfg("task.repetitons=2")


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        (["robot.camera.delay_periods=-1"], "robot.camera.delay_periods"),
        (["robot.encoder.delay_periods=-2"], "robot.encoder.delay_periods"),
        (["task.center=[0.9,0.9]"], "task.center"),
        (["task=contour", "task.center=[0.1,0.5]"], "task.center"),
        (["task=random", "task.start=[0.0,0.0]"], "task.start"),
        (["task.speed=0"], "task.speed"),
        (["controller.name=bogus"], "controller.name"),
        (["task.name=bogus"], "task.name"),
        (["robot.camera.distance=0.2"], "robot.camera"),
    ],
)
def test_bad_values_fail_with_the_key(make_cfg, overrides, key):
    with pytest.raises(ConfigError) as e:
        prepared_run(make_cfg(*overrides))
    assert e.value.key == key
    assert "\n" not in str(e.value)


def test_unknown_group_choice_is_one_line():
    msg = check_group_overrides(["task=foo"])
    assert msg is not None and "task=foo" in msg and "radial" in msg and "\n" not in msg
    assert check_group_overrides(["task=radial,contour", "controller=smith", "seed=3"]) is None


@pytest.mark.parametrize("task, held_out", [("radial", {"rotation_deg": 22.5}), ("contour", {"mirror": True})])
def test_the_delay_study_is_a_valid_paper_experiment_for_each_task(make_cfg, task, held_out):
    from cerebellum_lab.jobs.paper_config import validate_paper_config

    cfg = make_cfg("experiment=study/delay", f"task={task}")
    paper = validate_paper_config(cfg)
    assert paper["experiment"] == task and paper["held_out"] == held_out
    assert paper["baselines"] == ["jacobian", "smith"]


DERIVED_FROM_THE_ROBOT = ("theta_lower", "theta_upper", "steps_per_iteration")


@pytest.mark.parametrize(("schema", "runtime", "derived", "controller", "node", "number"), [
    ("SmithConfig", "cerebellum_lab.control.cb_controller:SmithSettings", (), "dm_cb", "controller.smith", "gain"),
    ("BabblingConfig", "cerebellum_lab.control.dm_training:BabblingSettings", (), "dm_cb", "controller.dm.babbling",
     "iterations"),
    ("CBCodingConfig", "cerebellum_lab.control.cerebellum:CBCoding", DERIVED_FROM_THE_ROBOT, "dm_cb",
     "controller.cb.coding", "mf_amplitude"),
    ("DMCodingConfig", "cerebellum_lab.control.differential_map:DMCoding", (*DERIVED_FROM_THE_ROBOT, "task_dim"),
     "dm_cb", "controller.dm.coding", "input_amplitude"),
    ("ConjunctiveCodeConfig", "cerebellum_lab.control.differential_map:ConjunctiveCode", (), "dm",
     "controller.coding.input_code", "directions"),
])
def test_a_controller_settings_schema_is_made_from_its_runtime_dataclass(make_cfg, schema, runtime, derived,
                                                                         controller, node, number):
    """One declaration of each field: the schema holds the runtime class's fields less what the controller
    derives, so a field added there is typed at composition at once; a misspelled or mistyped key is refused."""
    import dataclasses
    import importlib

    from cerebellum_lab.config import schema as schemas

    module, name = runtime.split(":")
    runtime_fields = [f.name for f in dataclasses.fields(getattr(importlib.import_module(module), name))]
    own = [f.name for f in dataclasses.fields(getattr(schemas, schema))]
    # config-only fields: kind (the code's pick), window_ms (the steps per window, or the control period's)
    assert [f for f in own if f not in ("kind", "window_ms")] == [f for f in runtime_fields if f not in derived]
    make_cfg(f"controller={controller}", f"{node}.{number}=3")  # the node is where the test says it is
    for bad in (f"{node}.not_a_field=1", f"{node}.{number}=not_a_number"):
        with pytest.raises((ConfigCompositionException, ConfigKeyError)):
            make_cfg(f"controller={controller}", bad)
