"""`rawseeds-portal`, the RAWSEEDS Benchmark Portal's command-line client.

Standard library, `requests` and the scoring engine (`scoring.engine`) only: it never imports
Django or the portal, so a researcher can use it with nothing but those installed.
"""

__version__ = "0.1.0"
