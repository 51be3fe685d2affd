"""The closed loop: tasks and their supervisor, the run's objects (robot, plant, camera, controller),
one control period after another, the metrics and the summary of a run, and one run into a folder.

Uses robot, control, recording and config; knows nothing of spiking kernels (controllers come from the
registry in ``cerebellum_lab.control``) nor of the jobs that combine runs.  Importing this package
registers the shipped tasks (``task_registry``).
"""

from cerebellum_lab.closed_loop.contour3d_task import Contour3dTask
from cerebellum_lab.closed_loop.contour_task import ContourTask
from cerebellum_lab.closed_loop.radial3d_task import Radial3dTask
from cerebellum_lab.closed_loop.radial_task import RadialTask
from cerebellum_lab.closed_loop.random3d_task import Random3dTask
from cerebellum_lab.closed_loop.random_task import RandomTask
from cerebellum_lab.closed_loop.task_registry import register_task

# Here rather than as decorators in their modules: the registry's order is the order of the choices a
# refusal lists (`unknown task; choose one of ['random', 'radial', 'contour', 'radial3d', …]`), which import sorting
# must not change.
for _task in (RandomTask, RadialTask, ContourTask, Radial3dTask, Random3dTask, Contour3dTask):
    register_task(_task)
