"""Gates: conditions on a sweep's statistics for CI, ``"<metric>.<statistic>" = "<operator> <number>"`` (or
``"failures" = "== 0"``), checked when the sweep file is read (an unknown metric, statistic or operator is an error
before anything runs) and judged on the statistics at the end (`judge`).

>>> gate, = parse_gates("x.toml: [gates]", {"max_tracking_error.p99": "< 1e-3"})
>>> gate.name, gate.operator, gate.threshold
('max_tracking_error.p99', '<', 0.001)
>>> judge([gate], {"metrics": {"max_tracking_error": {"p99": 2e-3}}, "failures": 0})[0].text
'max_tracking_error.p99 = 0.002, needs < 0.001'
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

#: The statistics a gate may name (`toolkit.sweep.summary.statistics`).
STATISTICS = ("min", "median", "mean", "p95", "p99", "max")
#: The scalar metrics of a run (``Rollout.metrics()``'s numbers, docs/scenario-format.md) and the run's wall time:
#: what summary.csv holds a column of and a gate may name.
METRICS = ("max_tracking_error", "max_tool_position_error", "max_position_error", "max_orientation_error",
           "saturated_fraction", "torque_agreement_mj_inverse", "torque_agreement_mj_inverse_published",
           "torque_agreement_samples", "null_space_posture_error", "realtime_factor", "simulated_time", "rate",
           "wall_time")
#: Counts a gate may name without a statistic.
COUNTS = ("failures", "runs")
OPERATORS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge, "==": operator.eq,
             "!=": operator.ne}
_CONDITION = re.compile(r"^\s*(<=|>=|==|!=|<|>)\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*$")


@dataclass(frozen=True)
class Gate:
    """One gate: what it reads (`name`: ``metric.statistic`` or a count), its operator and threshold."""

    name: str
    operator: str
    threshold: float

    @property
    def condition(self) -> str:
        """The condition as written: ``< 0.001``."""
        return f"{self.operator} {self.threshold:g}"


@dataclass(frozen=True)
class GateOutcome:
    """A gate judged: the value it read (NaN when no run gave one) and whether it holds."""

    gate: Gate
    value: float
    passed: bool

    @property
    def text(self) -> str:
        """One line: ``gate = value, needs condition``."""
        return f"{self.gate.name} = {self.value:.6g}, needs {self.gate.condition}"


def parse_gates(where: str, table: dict[str, Any]) -> tuple[Gate, ...]:
    """The gates of a [gates] table, checked; ValueError naming `where` and the gate."""
    gates = []
    for name, condition in table.items():
        here = f"{where}: {name!r}"
        if name not in COUNTS:
            metric, _, statistic = name.rpartition(".")
            if metric not in METRICS:
                raise ValueError(f"{here}: unknown metric {metric or name!r}; a gate is <metric>.<statistic> of "
                                 f"{list(METRICS)}, or one of {list(COUNTS)}")
            if statistic not in STATISTICS:
                raise ValueError(f"{here}: unknown statistic {statistic!r}; expected one of {list(STATISTICS)}")
        match = _CONDITION.match(condition) if isinstance(condition, str) else None
        if match is None:
            raise ValueError(f"{here}: the condition must be '<operator> <number>' with an operator of "
                             f"{list(OPERATORS)}, got {condition!r}")
        gates.append(Gate(name, match.group(1), float(match.group(2))))
    return tuple(gates)


def gate_value(gate: Gate, stats: dict[str, Any]) -> float:
    """The number `gate` reads from the statistics of `toolkit.sweep.summary.statistics` (NaN when absent)."""
    if gate.name in COUNTS:
        return float(stats[gate.name])
    metric, _, statistic = gate.name.rpartition(".")
    value = stats["metrics"].get(metric, {}).get(statistic)
    return math.nan if value is None else float(value)


def judge(gates: Sequence[Gate], stats: dict[str, Any]) -> list[GateOutcome]:
    """Each gate judged on `stats`; a NaN value (no run measured it) fails."""
    outcomes = []
    for gate in gates:
        value = gate_value(gate, stats)
        outcomes.append(GateOutcome(gate, value, not math.isnan(value) and OPERATORS[gate.operator](value, gate.threshold)))
    return outcomes
