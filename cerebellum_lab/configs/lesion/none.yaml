# No lesion: the intact cerebellum.
kind: none
fraction: 0.0
