"""The jobs: what a command does, above the pure layers.

* :mod:`.run`: a transient run into a directory (resume, signals, health, summary);
* :mod:`.analyze`: the dissipation analysis of a run directory;
* :mod:`.modes`: the modal analysis of a model into DIR/modes.json and figures;
* :mod:`.study`: a parametric study on local workers or a Dask cluster;
* :mod:`.reproduce`: the main job, the paper's results in one command;
* :mod:`.summary`: the one writer of DIR/summary.json.
"""
