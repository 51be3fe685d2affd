# `cerebellum-lab-network`: build a network from its YAML (configs/network/), drive it with a
# stimulus for a number of control iterations and print the firing rate of every population.
# It checks a network spec quickly (does the PC stay quiet until the IO drives it? can the DCN
# fire?) without a robot in the loop.
defaults:
  - network: cerebellum
  - _self_
  - override hydra/help: cerebellum_lab_network   # cerebellum_lab/config/help.py: this app's header, only user groups
  - override hydra/job_logging: cerebellum_lab   # console and <run>/<job>.log hold the same lines

seed: 0
export:
  # A PyNN script of the network instead of a run (issue 28): FILE.py, with its connection lists in FILE.npz beside
  # it, runs on a PyNN back-end as `python FILE.py nest` (cerebellum_lab/interop/pynn_script.py says how the
  # weights are converted). null: run the network here.
  pynn: null
iterations: 50            # control iterations (80 ms each by default): 4 s of network time
steps_per_iteration: 80   # the paper's iteration: "introducing the inputs for 80 ms"
learn: true               # STDP on (weights applied after each iteration with reward 1)
progress: true            # a progress bar on stderr
engine:                     # the spiking engine: the same spikes and weights on any thread count (bit for bit)
  # auto: `cores` threads for a network of at least auto_min_neurons neurons, 1 below (measured on 2 idle
  # cores, benchmarks/scale.py: 2 threads take 1.34x the time of 1 on the paper's 1200-neuron cerebellum,
  # 0.98x at 2200 neurons, 0.76x at 4200, 0.63x at 10 200); or a number of threads (1 ... NUMBA_NUM_THREADS).
  threads: auto
  # The cores auto may use. null: every core for one run, 1 in a sweep job (-m) and in the paper suite's
  # parallel experiments: a thread sharing its core with another job makes each step wait (measured 30x).
  cores: null
  auto_min_neurons: 4000
limits:                   # a config that needs more is refused up front, naming the key that makes it big
  memory_gb: null         # null: this machine's physical memory
  max_hours: 168          # estimated run time above which a run is refused: a week

stimulus:
  # Each assembly of these populations receives a Gaussian receptive-field current (the paper's MF
  # equation) for a value drawn uniformly in [0, 1] at each iteration, scaled by `amplitude`.
  gaussian:
    MF: {amplitude: 40.0, width: 1.0}   # as controller dm_cb (cb.coding.mf_amplitude)
  # Each assembly of these populations is, at each iteration with probability `p_active`, forced to
  # fire regularly at `rate_hz` (as the IO's teaching rule imposes α_IO_max on one assembly per DOF).
  forced_rate:
    IO: {rate_hz: 50.0, p_active: 0.5}  # α_IO_max of controller dm_cb
  noise_std: 0.0          # Gaussian current noise (NeMo units) added to every neuron each step

hydra:
  run:
    dir: runs/network/${network.name}/${now:%Y-%m-%d_%H-%M-%S-%f}   # claimed atomically; a taken name gets -1, -2, …
  sweep:
    dir: runs/multirun/network/${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra:job.num}
  job:
    name: network_cli      # the job's log, <run>/network_cli.log (the app's file name once gave it; apps/network.py now)
    chdir: false
