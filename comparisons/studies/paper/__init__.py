"""The paper's study from a validate run: figure pages like Lips & Modi's Figs. 3-11 and the claims table
(``xval paper RUN_DIR [--doc docs/paper-reproduction.md]``), and, on request, three studies that run models.

Input: the output folder of ``xval validate --suite paper`` with any models: each model's trajectories under
``scenarios/NAME/MODEL.parquet``, believed only as they were judged. The figures and the claims table are rebuilt
from them without running a model; the switch, choice and readings studies run models (from the run's cache
where it holds them).

- ``runs``: the stored trajectories, in the run's order of models;
- ``measures``: what a claim measures on a model's runs (the ``@measure`` decorator);
- ``claims``: the claim catalogue, as data;
- ``table``: the claims evaluated and the generated claims table;
- ``figures``: the figure PNGs and the HTML page, every model of the run drawn;
- ``switches``, ``choices``, ``readings``: the studies that run models (``--switches``, ``--choices``,
  ``--readings``).
"""

from __future__ import annotations

import json
from pathlib import Path

from comparisons.core import registry
from comparisons.outputs.doc_tables import update_doc_section
from comparisons.schedule import prefetch
from comparisons.studies.paper import choices, readings, switches
from comparisons.studies.paper.figures import write_figure_pages
from comparisons.studies.paper.runs import load_runs
from comparisons.studies.paper.table import claims_markdown, evaluate_claims, update_doc
from scenarios import Scenario
from scenarios.atomic import atomic_write_bytes


def write_paper_pages(
    run_dir: Path,
    doc: Path | None = None,
    with_switches: bool = False,
    with_choices: bool = False,
    with_readings: bool = False,
    workers: int | None = 0,
    scheduler: str | None = None,
    progress: bool = False,
) -> dict[str, Path]:
    """Figure pages and the claims table from a validate run, into ``RUN_DIR/paper/`` (and the generated tables of
    ``doc``); optionally the switch, choice and readings studies (the readings study runs the reference model itself,
    so it needs no stored trajectories). The model runs of the studies go first onto ``workers`` Dask processes or
    ``scheduler`` (``comparisons.schedule.prefetch``); each study then reads them from the run's cache, so the tables
    are the serial ones. Returns what was written, by name."""
    run_dir = Path(run_dir)
    runs = load_runs(run_dir)
    out = run_dir / "paper"
    paths: dict[str, Path] = {}
    cache = run_dir / "cache"

    def ahead(jobs: list[tuple[str, Scenario]]) -> None:
        prefetch(jobs, cache, workers, scheduler, progress)

    if with_readings:
        ahead(readings.readings_jobs())
        rd = readings.readings_markdown(readings.readings_study(cache))
        atomic_write_bytes(out / "readings.md", (rd + "\n").encode())
        paths["readings"] = out / "readings.md"
        if doc is not None:
            update_doc_section(Path(doc), readings.READINGS_BEGIN, readings.READINGS_END, rd)
        if not runs:
            return paths
    if not runs:
        raise FileNotFoundError(f"{run_dir}: no stored trajectories (run xval validate --suite paper first)")
    models = sorted(runs)  # the tables' columns and rows: by name, whatever the run's order
    rows = evaluate_claims(runs)
    table = claims_markdown(rows, models)
    atomic_write_bytes(out / "claims.md", (table + "\n").encode())
    atomic_write_bytes(out / "claims.json", json.dumps(rows, indent=2, default=str).encode())
    page = write_figure_pages(out, runs, table)
    if doc is not None:
        update_doc(Path(doc), table)
    paths.update({"claims": out / "claims.md", "html": page})
    if with_switches:
        ahead(switches.switch_jobs(tuple(models)))
        sw = switches.switches_markdown(switches.switch_study(cache, tuple(models)))
        atomic_write_bytes(out / "switches.md", (sw + "\n").encode())
        paths["switches"] = out / "switches.md"
        if doc is not None:
            update_doc_section(Path(doc), switches.SWITCH_BEGIN, switches.SWITCH_END, sw)
    if with_choices:
        ahead(choices.choice_jobs(list(runs[registry.DEFAULT_PAIR[0]])))
        ch = choices.choices_markdown(choices.choice_study(runs, cache))
        atomic_write_bytes(out / "choices.md", (ch + "\n").encode())
        paths["choices"] = out / "choices.md"
        if doc is not None:
            update_doc_section(Path(doc), choices.CHOICE_BEGIN, choices.CHOICE_END, ch)
    return paths
