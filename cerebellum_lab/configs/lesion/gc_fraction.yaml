# A random fraction of the granule cells removed (every synapse onto and out of them cut; which ones is
# drawn from the run's seed). Theory: a smaller expansion recoding, a coarser forward model.
#   cerebellum-lab experiment=paper/radial lesion=gc_fraction lesion.fraction=0.5
kind: gc_fraction
fraction: 0.5
