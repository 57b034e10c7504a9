"""Report sections, one module per study family."""
