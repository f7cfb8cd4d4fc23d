"""One module per CLI command, owning its logic: `add_arguments(parser)` and `run(args)`."""
