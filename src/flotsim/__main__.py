"""``python -m flotsim`` runs the command line."""

from flotsim.cli import main

raise SystemExit(main())
