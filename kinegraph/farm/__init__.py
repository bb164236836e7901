"""Rendering on a Dask cluster: frames rendered in worker processes, the film
assembled in order by the one encoder here.

``Animation.evaluate`` is pure and the CPU renderer is bit-exact for any thread count,
so a frame rendered on any worker is the frame a serial render makes. This package
only ships the animation to the workers, cuts the film into chunks of consecutive
frames (one Dask task each) and streams the finished pictures back in frame order;
Dask's scheduler does the placement, the retries and the recovery from lost workers.

Nothing here is imported unless a farm is asked for (``--workers``, ``--scheduler``,
``render_film(client=…)``): Dask costs start-up time the other commands do not pay.

- :func:`kinegraph.farm.cluster.open_client` — a local cluster of N worker processes,
  or a connection to a running ``dask scheduler``, with the package versions checked.
- :func:`kinegraph.farm.frames.farm_pictures` — the ordered stream of rendered frames.
"""
