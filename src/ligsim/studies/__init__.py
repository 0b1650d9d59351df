"""Reproducible pipelines of the reference studies (``ligsim reproduce STUDY``).

Each module builds its study from a bundled model and the published numbers in
``studies/data`` (every CSV row carries its source) and returns tables, labeled arrays and
headline numbers; figures and reports are drawn by ``ligsim.plot`` and ``ligsim.report``.
"""
