# @package _global_
# Train the differential map by motor babbling and grade it against the exact inverse Jacobian:
#   cerebellum-lab experiment=dm_babbling
#   cerebellum-lab experiment=dm_babbling controller=dm_paper      (the paper's network and random babbling)
#   cerebellum-lab experiment=dm_babbling controller.babbling.strategy=coverage
#   cerebellum-lab experiment=dm_babbling babbling_job.resume=runs/dm_babbling/<time>/dm_checkpoint.npz
defaults:
  - override /controller: dm

job: dm_babbling
babbling_job:
  grade_at: [500, 1000, 3000]   # iterations at which the map is graded (on a copy: training is unchanged)
  grid: 9                        # joint-space grid points per joint for grading (cerebellum-lab-grade-dm's default)
  margin_deg: 0.0                # the grid spans the whole joint range, limits included
  directions: 8                  # task-space directions per grid point
  grade_speed: 0.05              # m/s asked of the map when grading: the DM's coding.reference_speed, and
                                 # cerebellum-lab-grade-dm's default --speed, so the two grades agree
  resume: null                   # a dm_checkpoint.npz of an interrupted run of the same config and seed

hydra:
  run:
    dir: runs/dm_babbling/${now:%Y-%m-%d_%H-%M-%S-%f}
