"""The ``handsdvi`` command line: one module per sub-command."""
