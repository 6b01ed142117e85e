"""Command groups of the ``dexnet`` command line, one module per group."""
