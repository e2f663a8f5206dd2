"""The certifications of one pytest session: each run once, on the scenarios the session selected, by ``certify``.

The first item of a certification to run calls :func:`comparisons.studies.certify.certify` for every selected item
of it (``only=``), into its own folder under the output folder (locked while it runs, as ``xval certify`` locks
its ``--out``); that writes the suites' reports and ``conformance.json`` / ``conformance.md``. Every item then reads
its scenario's result: a pass passes, a scenario the model does not represent is skipped with the capability it
lacks, anything else fails with the evidence of ``comparisons.outputs.report.result_evidence``; when nothing of the
certification was applicable (NO VERDICT) every item fails: the gate fails closed.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

import pytest

from comparisons.core import identity
from comparisons.core.errors import InputError
from comparisons.core.outdir import OutputFolderError, output_folder
from comparisons.core.result import ScenarioResult
from comparisons.core.verdict import NOT_APPLICABLE, PASS
from comparisons.outputs.report import result_evidence, visible
from comparisons.pytest_plugin.marker import Case, Certification
from comparisons.studies.certify import NO_VERDICT, certify
from scenarios import ScenarioError

LOG = logging.getLogger("xval")


@dataclass(frozen=True)
class Settings:
    """The session's options (command line, else ini): where certificates go and how the runs are made."""

    out: Path  # the output folder; each certification in OUT/MODEL
    workers: int = 0  # 0: the model runs here, one after the other; N: a local Dask cluster of N workers
    plots: bool = False
    command: tuple[str, ...] = ("pytest",)


@dataclass(frozen=True)
class ScenarioVerdict:
    """What the ``xval_scenario`` fixture gives a test: one scenario's judged result in its certification."""

    model: str
    reference: str
    suite: str  # the suite's label
    name: str  # the scenario's name
    result: ScenarioResult  # every check with its evidence, the metrics, each model's identity
    certificate: Path  # the certification's conformance.md
    outcome: str  # the certification's outcome (comparisons.studies.certify.OUTCOMES)
    outcome_reason: str = ""

    @property
    def verdict(self) -> str:
        return self.result.verdict

    @property
    def passed(self) -> bool:
        """The item passes: the scenario passed (in a certification that judged something)."""
        return self.result.verdict == PASS and self.outcome != NO_VERDICT

    @property
    def report(self) -> Path:
        """The suite's report, with every check of the scenario and its plots when they were made."""
        return self.certificate.parent / self.suite / "report.md"

    @property
    def evidence(self) -> str:
        """Why the scenario does not pass (empty for a pass), as the failure message shows it."""
        if self.passed:
            return ""
        if self.outcome == NO_VERDICT:
            return visible(
                f"xval certify {self.model} against {self.reference}: {NO_VERDICT} ({self.outcome_reason}); "
                f"a gate with nothing applicable fails (fail closed). {self.name}: {self.result.error}"
            )
        head = f"{self.name} (suite {self.suite}): {self.verdict.upper()}, {self.model} against {self.reference}"
        lines = [head, *(f"  {line}" for line in result_evidence(self.result))]
        lines.append(f"evidence: {self.report}; certificate ({self.outcome}): {self.certificate}")
        return visible("\n".join(lines))


@dataclass
class Run:
    """One certification of the session: what it asks, the items selected, and once run its document."""

    cert: Certification
    out_dir: Path | None = None
    selected: set[str] = field(default_factory=set)
    doc: dict | None = None
    error: str | None = None
    results: dict[tuple[str, str], ScenarioResult] = field(default_factory=dict)

    def ensure(self, settings: Settings) -> None:
        """Certify the selected scenarios, once; an input the run refuses is kept as this run's error."""
        if self.doc is not None or self.error is not None:
            return
        assert self.out_dir is not None, "the output folder is assigned when collection finishes"
        before = identity.command_line()
        identity.set_command(settings.command)
        try:
            with output_folder(self.out_dir, option="--xval-out", log=LOG.info) as out:
                self.doc = certify(
                    self.cert.model, out, suites=self.cert.suites, reference=self.cert.reference,
                    overrides=self.cert.overrides, only=frozenset(self.selected), plots=settings.plots,
                    progress=False, log=LOG.info, workers=settings.workers,
                )  # fmt: skip
        except (InputError, ScenarioError) as exc:
            self.error = f"{type(exc).__name__}: {exc}"
            if isinstance(exc, OutputFolderError) and os.environ.get("PYTEST_XDIST_WORKER"):
                self.error += ("; under pytest-xdist keep a certification's items in one worker: --dist loadgroup (the "
                               "plugin groups them) or --dist loadfile")  # fmt: skip
            return
        except Exception as exc:  # a bug or a broken model: this item shows the traceback, the others the message
            self.error = f"{type(exc).__name__}: {exc}"
            raise
        finally:
            identity.set_command(before)
        for row in self.doc["results"]:
            row = dict(row)
            suite = row.pop("suite")
            self.results[(suite, row["name"])] = ScenarioResult.from_dict(row)

    def verdict(self, case: Case, settings: Settings) -> ScenarioVerdict:
        """The case's ScenarioVerdict; a skip for a scenario the model does not represent, a failure when there is
        no result to give (the certification could not run, or judged nothing)."""
        self.ensure(settings)
        what = f"xval certify {self.cert.model} against {self.cert.reference}"
        if self.error is not None:
            _fail(f"{what}: could not run: {self.error}")
        assert self.doc is not None and self.out_dir is not None
        result = self.results.get((case.suite, case.name))
        if result is None:
            _fail(f"{case.name} (suite {case.suite}): not in the certificate {self.out_dir / 'conformance.json'}")
        if result.verdict == NOT_APPLICABLE and self.doc["outcome"] != NO_VERDICT:
            pytest.skip(visible(f"{self.cert.model} does not represent {case.name}: {result.error}"))
        return ScenarioVerdict(self.cert.model, self.cert.reference, case.suite, case.name, result,
                               self.out_dir / "conformance.md", self.doc["outcome"],
                               self.doc["outcome_reason"])  # fmt: skip

    def summary(self) -> str | None:
        """The terminal summary's line of this certification (None when none of its items ran)."""
        what = f"xval certify {self.cert.model} against {self.cert.reference}"
        if self.error is not None:
            return f"{what}: could not run: {self.error}"
        if self.doc is None:
            return None
        s = self.doc["summary"]
        return (f"{what}: {self.doc['outcome']} ({s['passed']} passed, {s['failed']} failed, {s['incomplete']} "
                f"incomplete, {s['errors']} errors, {s['not_applicable']} not applicable): "
                f"{self.doc['outcome_reason']}; {self.out_dir / 'conformance.md'}")  # fmt: skip


def _fail(message: str) -> NoReturn:
    pytest.fail(message, pytrace=False)
