"""The command line: one module per command (``add_arguments``, ``run``) that parses options,
calls one library function and prints. ``rapidgen.cli.main`` dispatches."""
