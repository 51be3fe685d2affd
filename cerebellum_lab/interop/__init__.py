"""This project's networks in other simulators' terms: a compiled network as a standalone PyNN script
(:mod:`~cerebellum_lab.interop.pynn_script`), which NEST runs through pyNN.nest (issue 28).

Uses network and storage; the jobs (``jobs/network_run``'s ``export.pynn``, ``jobs/nest_crosscheck``) use it.
"""
