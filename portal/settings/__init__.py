"""Settings: `base` is the embedded default (SQLite, filesystem broker), `production` requires
every value that must be set, `test` points the suite at PostgreSQL and Redis."""
