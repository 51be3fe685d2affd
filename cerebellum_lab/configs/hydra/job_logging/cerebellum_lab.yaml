# Python logging of cerebellum-lab's jobs (Hydra's job_logging group; selected in config.yaml and
# network_run.yaml). The console and <run folder>/<job name>.log (cli.log) get the same lines:
# - results (the run's summary, its folder) on stdout: `cerebellum-lab ... > out.txt` keeps only them;
# - status lines (which DM is used, which phase runs) on stderr, where the progress bars are too;
# - the log file holds both, with times and levels.
# The bars write through the logging handlers (cerebellum_lab/console.py), so a status line never lands
# inside a bar. A refusal of bad input is not logged: it stays one line on stderr.
version: 1
formatters:
  console:
    format: '%(message)s'
  file:
    format: '[%(asctime)s][%(name)s][%(levelname)s] %(message)s'
handlers:
  stdout:
    class: logging.StreamHandler
    formatter: console
    stream: ext://sys.stdout
  stderr:
    class: logging.StreamHandler
    formatter: console
    stream: ext://sys.stderr
  file:
    class: logging.FileHandler
    formatter: file
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
loggers:
  cerebellum_lab.results:
    level: INFO
    handlers: [stdout, file]
    propagate: false
  cerebellum_lab:
    level: INFO
    handlers: [stderr, file]
    propagate: false
root:
  level: WARNING           # other libraries' warnings, not their chatter
  handlers: [stderr, file]
disable_existing_loggers: false
