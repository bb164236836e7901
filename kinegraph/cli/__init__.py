"""The ``kinegraph`` command line (see :mod:`kinegraph.cli.main`)."""
