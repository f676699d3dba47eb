"""Every test run checks the simulation's invariants (facesim.sim.check_invariants)."""

import os

os.environ.setdefault("FACESIM_DEBUG", "1")
