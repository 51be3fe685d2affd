# The paper's cerebellum, pinned: its antisymmetric STDP on the PC's own spikes, gated per PC group by the
# climbing fibres (teaching: push_pull), and no developmental phase (it learns only in the task). Today this is
# also what `hand` (the default) gives; this preset keeps naming it should the default change.
#   controller/cb=paper
coding:
  teaching: push_pull
babbling:
  iterations: 0
