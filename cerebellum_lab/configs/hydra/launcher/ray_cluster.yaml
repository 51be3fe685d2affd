# @package hydra.launcher
# A running Ray cluster through Hydra's Ray launcher: each job of a -m sweep is one Ray task.
#   cerebellum-lab -m experiment=study/lesions hydra/launcher=ray_cluster                    # $RAY_ADDRESS
#   cerebellum-lab -m experiment=study/delay hydra/launcher=ray_cluster hydra.launcher.ray.init.address=ray://head:10001
# `hydra/launcher=ray` (the plugin's own entry) starts a local Ray instance instead, on this machine's cores.
# Every node needs this package installed (same version) and the sweep folder on a disk the nodes and
# this machine share: Ray runs the job where it likes, and the job writes its run folder itself.
# Results are bit-for-bit those of a local sweep (tests/experiments/test_launchers.py checks basic,
# joblib, submitit_local and ray against each other).
defaults:
  - ray

ray:
  init:
    # The cluster to join: `auto` finds the one this machine belongs to (`ray start` ran here), or give
    # ray://<head>:10001 for a remote head node. $RAY_ADDRESS, when set, wins over `auto`.
    address: ${oc.env:RAY_ADDRESS,auto}
    # The plugin gives a local instance 75 MB of object store unless this key is set; Ray refuses any
    # value when joining a running cluster (its size is the cluster's), so it is set, to nothing.
    object_store_memory: null
  remote:
    num_cpus: 1            # one core per job: the engine runs one thread per job
    max_retries: 0         # a job that dies is not rerun behind the user's back (a rerun starts from scratch)
