"""`python -m rawseeds_client`: the same as `rawseeds-portal`."""

from rawseeds_client.cli import main

raise SystemExit(main())
