# GC -> PC plasticity blocked (the IO still fires and drives the PC and DCN while teaching). Theory: as
# the IO lesion for what is learnt, with the climbing-fibre drive itself intact.
kind: pf_plasticity
fraction: 0.0
