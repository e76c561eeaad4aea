"""nctraj: G-code to joint trajectories, with limits proven and a servo loop simulated."""
__version__ = "0.1.0"
