"""Which cause fits the pattern: rank candidate faults by the residuals they predict to be biased.

One biased residual says something is wrong; which residuals are biased *together* says what. A
candidate ``expects`` some monitors to be biased and may ``expects_quiet`` others: a wheel of the
wrong radius biases its speed residual but still agrees with the IMU, a slipping wheel biases
both, and the quiet expectation is what separates the two.

The scores are ranking aids, **not probabilities**: 0.9 means the cause explains the observed
pattern about nine tenths as well as a textbook instance would, nothing more. Nothing here has been
validated against a population of real faults.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from physics_core.core.numerics import java_format
from physics_core.diagnostics.residual import ModelResidualMonitor
from physics_core.errors import ConfigurationError

__all__ = ["Candidate", "FaultIsolator", "Finding", "SCORES_ARE_NOT_PROBABILITIES"]

SCORES_ARE_NOT_PROBABILITIES = (
    "scores rank causes by how well they fit the pattern of biased residuals; they are not probabilities"
)
_STRONG_SCORE = 0.7


class Candidate:
    """A possible cause and the residual pattern it predicts; build it with chained calls."""

    def __init__(self, name: str) -> None:
        if name is None or not str(name).strip():
            raise ValueError("Candidate.name: a cause needs a name, got a blank one")
        self.name = str(name)
        self._expects: dict[str, float] = {}
        self._quiet: dict[str, float] = {}

    def expects(self, monitor: str, weight: float = 1.0) -> Candidate:
        """This cause biases ``monitor``; re-declaring a monitor replaces its weight."""
        if not (weight > 0.0):
            raise ValueError(f"Candidate({self.name}).expects({monitor}): weight must be > 0, got {weight!r}")
        self._expects[monitor] = float(weight)
        return self

    def expects_quiet(self, monitor: str, penalty: float = 1.0) -> Candidate:
        """This cause leaves ``monitor`` unbiased; a bias there counts against it."""
        if not (penalty > 0.0):
            raise ValueError(
                f"Candidate({self.name}).expects_quiet({monitor}): penalty must be > 0, got {penalty!r}"
            )
        self._quiet[monitor] = float(penalty)
        return self

    @property
    def expected(self) -> dict[str, float]:
        return dict(self._expects)

    @property
    def expected_quiet(self) -> dict[str, float]:
        return dict(self._quiet)


@dataclass(frozen=True, slots=True)
class Finding:
    """One ranked cause: its score (not a probability) and the monitors for and against it."""

    cause: str
    score: float
    supporting: tuple[str, ...]
    contradicting: tuple[str, ...]

    def is_strong(self) -> bool:
        return self.score >= _STRONG_SCORE and not self.contradicting

    def describe(self) -> str:
        text = f"{self.cause} (score {java_format(self.score, 2)})"
        if self.supporting:
            text += " - supported by " + ", ".join(self.supporting)
        if self.contradicting:
            text += "; but " + ", ".join(self.contradicting) + " should have stayed quiet"
        return text


class FaultIsolator:
    """Ranks ``candidates`` against the current bias verdicts of ``monitors`` (keyed by name)."""

    def __init__(self, monitors: Iterable[ModelResidualMonitor], candidates: Iterable[Candidate]) -> None:
        self._monitors: dict[str, ModelResidualMonitor] = {}
        for monitor in monitors:
            if monitor is None:
                raise ValueError("FaultIsolator.monitors: a monitor is None")
            self._monitors[monitor.name] = monitor  # a repeated name replaces the earlier monitor
        self._candidates: list[tuple[str, tuple[tuple[str, float], ...], tuple[tuple[str, float], ...]]] = []
        for candidate in candidates:
            if not candidate.expected:
                raise ConfigurationError(
                    f"FaultIsolator: candidate {candidate.name} expects no residual to be biased "
                    "(declare at least one expects)"
                )
            for monitor_name in list(candidate.expected) + list(candidate.expected_quiet):
                if monitor_name not in self._monitors:
                    raise ConfigurationError(
                        f"FaultIsolator: candidate {candidate.name} names residual {monitor_name}, "
                        f"which is not a registered monitor (known: {', '.join(self._monitors) or 'none'})"
                    )
            self._candidates.append(
                (candidate.name, tuple(candidate.expected.items()), tuple(candidate.expected_quiet.items()))
            )

    def monitors(self) -> dict[str, ModelResidualMonitor]:
        return dict(self._monitors)

    def rank(self) -> list[Finding]:
        """Causes scoring above 0, best first; ties keep the order the candidates were given."""
        findings = []
        for name, expects, quiet in self._candidates:
            total = sum(weight for _, weight in expects)
            positive, supporting = self._biased(expects)
            penalty, contradicting = self._biased(quiet)
            score = max(0.0, (positive - penalty) / total)
            if score > 0.0:
                findings.append(Finding(name, score, tuple(supporting), tuple(contradicting)))
        findings.sort(key=lambda f: -f.score)  # stable: ties keep registration order
        return findings

    def _biased(self, weights: tuple[tuple[str, float], ...]) -> tuple[float, list[str]]:
        """The weighted evidence of the biased monitors among ``weights`` (each bias capped at
        1) and their names: a candidate's support from what it expects, its penalty from what it
        expects quiet."""
        evidence = 0.0
        names = []
        for monitor_name, weight in weights:
            monitor = self._monitors[monitor_name]
            if monitor.is_biased():
                evidence += weight * min(1.0, monitor.normalized_bias())
                names.append(monitor_name)
        return evidence, names

    def most_likely(self) -> Finding | None:
        ranked = self.rank()
        return ranked[0] if ranked else None

    def has_anomaly(self) -> bool:
        """Any registered monitor biased, even one no candidate mentions."""
        return any(m.is_biased() for m in self._monitors.values())

    def describe(self) -> str:
        ranked = self.rank()
        if not ranked:
            return "no model residuals are biased - nothing to isolate"
        return "\n".join([f.describe() for f in ranked] + [f"({SCORES_ARE_NOT_PROBABILITIES})"])
