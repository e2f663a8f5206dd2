"""Studies built on validation runs: the paper's claims, convergence, parametric sweeps and stability maps,
and model certification."""
