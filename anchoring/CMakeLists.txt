# The anchoring library: sources are added here as the module grows.
