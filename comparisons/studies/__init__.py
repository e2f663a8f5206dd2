"""Studies built on validation runs: certification of a model and verification of a stored folder, the paper's
figures and claims, the distance of two models under refinement and their whole histories at converged settings,
parametric sweeps and stability maps."""
