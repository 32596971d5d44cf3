"""pact-drake: a Drake testbed for PACT (proactive asking for continual task assistance)."""

__version__ = "0.1.0"
