"""One router module per domain; each exposes ``router`` (collected by create_app)."""
