"""One module per machine kind, each defining a ``Kinematics`` class (see base.py)."""
