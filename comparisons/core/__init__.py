"""The comparison core: alignment, metrics, motion classes, verdicts, the model registry, the regression gate,
and the plumbing every command shares (errors, strict JSON, output folders). Imports no output writer."""
