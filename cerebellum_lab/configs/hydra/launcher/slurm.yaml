# @package hydra.launcher
# A SLURM cluster through Hydra's submitit launcher: each job of a -m sweep is one array task.
#   cerebellum-lab -m experiment=study/lesions hydra/launcher=slurm hydra.launcher.partition=cpu
#   cerebellum-lab -m experiment=study/delay hydra/launcher=slurm hydra.launcher.account=mylab \
#       hydra.launcher.timeout_min=240 hydra.launcher.array_parallelism=64
# The sweep folder must be on a disk every node sees (it is: runs/ under the directory you start in, if
# that is a shared home or project disk). Results are bit-for-bit those of a local sweep: every number
# comes from (seed, object name), and kernels compile per process without Numba's racing disk cache.
defaults:
  - submitit_slurm

partition: null            # sbatch --partition; your cluster's CPU partition
account: null              # sbatch --account, where clusters bill by project
qos: null                  # sbatch --qos
timeout_min: 120           # sbatch --time, minutes per job: a paper experiment takes 2-10 min on one core,
                           # a delay-study job at D = 8 up to ~20; this leaves room for slow nodes
cpus_per_task: 1           # the engine runs one thread per job (engine.threads is the speed issue's)
mem_gb: 4                  # the paper's networks need < 1 GB; raise it for a 10^5-GC cerebellum (limits.memory_gb)
tasks_per_node: 1
nodes: 1
array_parallelism: 256     # how many jobs run at once
max_num_timeout: 0         # a job that hits its time limit is not resubmitted (a rerun starts from scratch)
additional_parameters: {}  # any other sbatch option, e.g. {mail-user: me@lab.org, mail-type: END}
setup: null                # shell lines before srun, e.g. ["module load python/3.11", "source venv/bin/activate"]
