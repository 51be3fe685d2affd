# cerebellum-lab: one closed-loop experiment = robot + task + controller (+ optional experiment preset).
# Run from the repository root:  cerebellum-lab task=radial controller=jacobian robot.camera.delay_periods=3 seed=1
# Sweeps:                        cerebellum-lab -m seed=0,1 hydra/launcher=joblib
defaults:
  - _self_
  - robot: ur3
  - task: radial
  - controller: jacobian
  - lesion: none            # the paper's "cerebellar disfunctions": none, io, pf_plasticity, pc, dcn, gc_fraction
  - paper_dm: paper         # the DM inside the paper experiments: paper (the paper's map) or best (controller/dm.yaml)
  - experiment: null        # e.g. experiment=classical_table (files in configs/experiment/, `# @package _global_`)
  - override hydra/help: cerebellum_lab   # cerebellum_lab/config/help.py: this app's header, only user groups
  - override hydra/job_logging: cerebellum_lab   # console and <run>/<job>.log hold the same lines

job: servo                  # servo: run the task with the controller; dm_babbling: train + grade a DM;
                            # paper: one of the paper's experiments with and without the cerebellum
paper: null                 # the paper experiment's settings (configs/experiment/paper/*.yaml)
seed: 0                     # every random draw comes from (seed, object name) -> same config + seed = same numbers
figures: true               # render the paper-style plot of the task into the run folder (analysis.figures.plot_run)
progress: true              # tqdm bar over control iterations on stderr; false for batch jobs / CI
log_mcap: true              # write log.mcap (simulated-time log of states, targets, commands, internals)
recording:                  # what log.mcap holds (docs: cerebellum_lab/recording/spikes.py)
  # Spike rasters are most of a cerebellum run's log (one per control period). json: readable by any
  # JSON tool; compact: the same messages as protobuf, which Foxglove and read_run decode too, several
  # times smaller; off: none (no DCN rasters in the paper report).
  spikes: json              # json | compact | off
  # Whose spikes, every period (the window that made the period's command and prediction): outputs = each
  # network's output layer (the DM's `output`, the cerebellum's `DCN`), what the controller acts on; all =
  # every population (GC's make that the largest part of the log); or a list, e.g. [DCN, PC, GC]. The IO
  # is silent in a prediction window (it fires in the teaching windows, which are not logged). The NWB
  # export (cerebellum-lab-export --populations) writes the units of what was recorded.
  populations: outputs
live:                       # watch the run while it goes (cerebellum_lab/recording/live.py)
  # true: the log's topics also go to a Foxglove WebSocket server (foxglove-sdk, subprotocol foxglove.sdk.v1)
  # as they are written: Foxglove → Open connection → Foxglove WebSocket → ws://host:port, with the layout
  # foxglove/cerebellum_lab.json. log.mcap is written the same with and without it.
  enabled: false
  host: 127.0.0.1           # the address the server binds: this machine only, by default
  port: 8765                # Foxglove's default; 0: any free port (printed when the run starts)
export:                     # what cerebellum-lab-export writes into the NWB file's metadata (DANDI's fields)
  # Who and where: none by default, since a script cannot know; set them for a file you share, e.g.
  # export.experimenter=["Doe, Jane"] export.institution="…" (DANDI suggests both; it requires neither).
  experimenter: []          # "Last, First" names (NWB's form)
  institution: null
  lab: null
  # Empty by default: Neo 0.14's NWBIO cannot read a file that has keywords (it passes pynwb's string
  # dataset on as an annotation and refuses it), and Neo is how PyNN users read spikes. Set them for DANDI.
  keywords: []
  # DANDI requires a subject with an id, a species, a sex and an age. Nothing here was recorded from an
  # animal, so these describe the simulated model honestly:
  subject:
    subject_id: null        # null: cerebellum-lab-<DM network>-seed<seed>: one model, a paper experiment's phases its sessions
    # NCBI Taxonomy 32630, "synthetic construct" (the taxon for artificial entities): no animal species applies
    species: http://purl.obolibrary.org/obo/NCBITaxon_32630
    sex: O                  # NWB's "other": a model has no sex (U, "unknown", would say there is one to know)
    age: P0D                # ISO 8601: the networks are built when the run starts (a babbled DM is loaded)
    description: "A simulated model, not an animal: the spiking networks of cerebellum_lab (Izhikevich neurons, 1-ms steps) driving a simulated arm."
engine:                     # the spiking engine: the same spikes and weights on any thread count (bit for bit)
  # auto: `cores` threads for a network of at least auto_min_neurons neurons, 1 below (measured on 2 idle
  # cores, benchmarks/scale.py: 2 threads take 1.34x the time of 1 on the paper's 1200-neuron cerebellum,
  # 0.98x at 2200 neurons, 0.76x at 4200, 0.63x at 10 200); or a number of threads (1 ... NUMBA_NUM_THREADS).
  threads: auto
  # The cores auto may use. null: every core for one run, 1 in a sweep job (-m) and in the paper suite's
  # parallel experiments: a thread sharing its core with another job makes each step wait (measured 30x).
  cores: null
  auto_min_neurons: 4000
limits:                     # a config that needs more is refused up front, naming the key that makes it big
  memory_gb: null           # null: this machine's physical memory; raise it only if the machine has more
  max_hours: 168            # estimated run time (every goal timing out) above which a run is refused: a week

hydra:
  run:
    # The preflight creates this folder atomically before Hydra starts; if the name is taken (two runs
    # in the same microsecond) it takes <name>-1, -2, … An explicit hydra.run.dir must not hold files.
    # robot.runs_folder keeps another robot's runs apart: robot=planar3 runs land in runs/planar3/<task>/….
    dir: runs/${robot.runs_folder}${task.name}/${controller.name}/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra.job.num}_${task.name}_${controller.name}_seed${seed}
  callbacks:
    # a sweep on Ray or submitit: one result line per job on the console (cerebellum_lab/apps/sweep_console.py)
    console:
      _target_: cerebellum_lab.apps.sweep_console.SweepConsole
  job:
    name: cli               # the job's log, <run>/cli.log (the app's file name once gave it; apps/main.py now)
    chdir: false            # relative paths stay relative to where the command was started (the repo root)
