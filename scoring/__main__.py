"""`python -m scoring`: the portal's scoring engine on a researcher's own files."""

from scoring.engine.cli import main

raise SystemExit(main())
