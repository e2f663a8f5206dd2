"""The comparisons: run the registered models on the scenarios, compare every model with the first, judge each pair
against the scenario's criteria (failing closed), bind every stored result to what produced it, and report.

Layers, each importing only the ones below it (the import-linter contract in ``pyproject.toml``):

- ``comparisons.cli``: the ``xval`` command line (every command and exit code in its docstring);
- ``comparisons.pytest_plugin``, beside the CLI and independent of it: ``@pytest.mark.xval_certify``, a model's
  own test suite gating on certification (``docs/external/pytest-plugin.md``);
- ``comparisons.studies``: what builds on validations: ``certify`` (conformance of a model), ``verify`` (does a
  folder still hold?), ``paper`` (the paper's figures and claims), ``refinement_distance`` (``xval converge``),
  ``converged`` (``xval converged``), ``sweep`` and ``stability_map`` (``xval sweep``);
- the runner layer, from the top: ``runner`` (``validate_scenarios``: plan each scenario, resume), ``judge``
  (``compare_frames``: align, measure, judge a pair, and the result of every other outcome), ``schedule`` (serial
  or Dask execution of the model runs, longest first; ``prefetch`` for the studies), ``cache`` (``run_model``: a
  trajectory through the identity-bound cache), ``rundir`` (the output folder's files, results saved sealed and
  loaded back for resume);
- ``comparisons.outputs``: what a run writes for people: ``report`` (HTML, Markdown, metrics.json, JUnit),
  ``plots``, ``recording`` (rerun), ``doc_tables`` (generated tables inside documents);
- ``comparisons.core``: alignment, metrics, motion classes, verdicts, the model ``registry``, the ``gate``,
  ``identity`` and digests, external trajectories, and the plumbing every command shares.

The data flow of ``xval validate``: a scenario (``scenarios.load``) -> each model's ``ModelSpec.simulate``, through
``cache.run_model`` -> a trajectory DataFrame -> ``core.align`` -> ``core.metrics`` -> ``core.verdict`` -> a
``core.result.ScenarioResult`` per pair, saved by ``rundir`` -> ``outputs.report``.
"""
