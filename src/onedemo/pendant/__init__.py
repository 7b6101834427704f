"""The web teach pendant: a local FastAPI server, its JSON API and its page (docs/pendant.md)."""
