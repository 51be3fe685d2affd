"""A run's spikes and synaptic weights in the field's format: NWB (Neurodata Without Borders), via pynwb.

``cerebellum-lab-export RUN_DIR --format nwb`` writes ``RUN_DIR/export.nwb``.

**Why NWB and not Neo.** Neo is an in-memory object model with many IO back-ends, not a file format:
a "Neo export" would still have to pick a file, and Neo's writable back-ends are NWB (``NWBIO``, through
pynwb), NIX (needs ``nixio``), MATLAB files, or pickle (which this project never writes). Neo also has
no place for synaptic weights, only free-form annotations. NWB holds both: spike trains in the standard
``Units`` table and the weights as typed tables in a processing module, with the run's config and
provenance as file metadata, in one HDF5 file that is checked against a published schema
(``pynwb.validate``). It is the format of the DANDI archive and is opened by pynwb (Python), MatNWB
(MATLAB) and HDFView, and by Neo's own ``neo.io.NWBIO`` — which is how PyNN users receive data
(``Population.get_data()`` returns Neo blocks) and how Elephant and Viziphant read spikes. Brian2 and
Nengo have no native file format of their own; their users load spike times as arrays, which
``pynwb.NWBHDF5IO(path).read().units`` gives directly. So NWB reaches every one of them with one file,
where Neo would reach them only by writing that same NWB file with less in it.

Modules: :mod:`~cerebellum_lab.export.run_folder` reads and checks a run folder (spikes, populations,
config, provenance), :mod:`~cerebellum_lab.export.weights` finds the saved weights of each network,
:mod:`~cerebellum_lab.export.nwb` writes the file, :mod:`~cerebellum_lab.apps.export` is the command.
"""
