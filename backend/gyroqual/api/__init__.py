"""The web layer: FastAPI routers translate requests to domain calls and back, nothing else."""
