"""``python -m handsdvi`` runs the command line."""

from handsdvi.cli.main import main

main()
