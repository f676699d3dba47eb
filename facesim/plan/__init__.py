"""facesim.plan: the command vocabulary, the per-cycle task graph, strategies and gates."""
