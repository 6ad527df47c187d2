"""Hyper-parameter sweeps of the learning methods: Optuna studies run on local processes or Dask.

:mod:`.space` parses and checks search spaces, :mod:`.trial` is one training run on a worker,
:mod:`.engines` says where runs execute, :mod:`.study` runs a resumable study, :mod:`.outputs`
writes ``results.csv``, ``best.yaml`` and ``heatmap.png``, :mod:`.choices` names the objectives
and samplers. Import from the modules: the package itself loads nothing, so that the command
line does not load Optuna unless it sweeps.
"""
