"""The outcome of one scenario for one pair of models: the entry of metrics.json, result.json and the reports."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class ScenarioResult:
    """Outcome of one scenario for one pair (reference A, compared model B); an entry of metrics.json."""

    name: str
    title: str
    source: str
    verdict: str  # comparisons.core.verdict.VERDICTS: "pass" | "incomplete" | "fail" | "error" | "not applicable"
    models: tuple[str, str]
    checks: list[dict] = field(default_factory=list)
    metrics: dict[str, dict] = field(default_factory=dict)
    worst_channel: str = ""
    worst_normalized: float | None = None
    worst_check: dict | None = None  # the check with the largest margin (measured / limit), or a failed one
    large_excursion_s: dict[str, float | None] = field(default_factory=dict)  # model -> first large excursion
    motion: dict[str, dict] = field(default_factory=dict)  # model -> comparisons.core.motion.MotionClass.as_dict()
    window_end_s: float | None = None
    wall_time_s: dict[str, float] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    scenario_hash: str = ""
    error: str = ""
    failures: dict[str, dict] = field(default_factory=dict)  # model -> {t_s, message, partial}: a model failed
    missing: dict[str, list[str]] = field(default_factory=dict)  # model -> capabilities it lacks (not applicable)
    artifacts: dict[str, str] = field(default_factory=dict)
    #: what produced it (comparisons.core.identity): the scenario, each model's name, version, code and options, the
    #: judging code, the environment; a stored result is reused only when this equals the installed identity
    identity: dict[str, Any] = field(default_factory=dict)
    #: relative path of each artifact written -> its digest ("trajectory:" + the data's digest for a trajectory,
    #: else the file's sha256): the evidence judged is the evidence stored
    artifact_digests: dict[str, str] = field(default_factory=dict)
    digest: str = ""  # sha256 of the rest of the stored result (comparisons.core.identity.seal)

    def as_dict(self) -> dict:
        return dict(self.__dict__, models=list(self.models))

    @classmethod
    def from_dict(cls, d: dict) -> ScenarioResult:
        d = dict(d)
        d["models"] = tuple(d["models"])
        return cls(**d)

    def worst_text(self) -> str:
        """The console's summary of the pair's worst channel: ``worst pitch_rad 4.566e-06``, or what stands in
        for it (a channel whose error is not finite; no channel compared, and why)."""
        import math

        value = self.worst_normalized
        if self.worst_channel and value is not None and math.isfinite(value):
            return f"worst {self.worst_channel} {value:.4g}"
        if self.worst_channel:
            return f"worst {self.worst_channel}: not finite"
        why = " ".join(self.error.split())
        why = why if len(why) <= 120 else why[:117] + "..."
        return f"no channel compared ({why})" if why else f"no channel compared ({self.verdict})"

    @property
    def determinism_check(self) -> bool:
        """A model compared with itself ("reference:A" vs "reference:B"): a check that it is deterministic, not a
        validation of it."""
        a, b = (m.split(":")[0] for m in self.models)
        return a == b

    @property
    def compared(self) -> str:
        """The compared model B's label: names the pair's folder (``vs-B``)."""
        return self.models[1]
