# The Purkinje cells silenced: every synapse onto and out of them cut. Theory: the cortex's learnt
# output is gone; the DCN answer the mossy fibres alone.
kind: pc
fraction: 0.0
