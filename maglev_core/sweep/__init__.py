"""Gain maps and Monte-Carlo robustness at scale (``maglev sweep``, ``maglev montecarlo``,
``maglev analyze --map``); see docs/sweeps.md.

Modules, one concept each:

``spec``       grid axes, distributions, compared variants: parsing and validation
``engine``     the batch engine: one scenario run per point (exactly ``maglev simulate``), flattened
``backends``   where batches run: a local process pool or a Dask distributed cluster
``runner``     batches through a backend with progress, journal and Ctrl-C
``stability``  linear stability margins over a grid (the analysis's loops, reused along a row)
``stats``      Monte-Carlo summaries and paired comparisons with 95 % intervals
``results``    CSV, netCDF (xarray), JSON outputs, written atomically; the resume journal
``heatmap``    the 2-D map PNG with the linear stability boundary
``cli``        the subcommands' arguments and handlers
"""
