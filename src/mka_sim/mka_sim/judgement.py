"""The simulated cell's verdict on one grasp attempt, and its /diagnostics form both ways.

:class:`~.hold_judge.HoldJudge` makes it, sim_cell_node reports :meth:`Judgement.values`,
and the cell reads it back with :meth:`Judgement.from_values`. Pure: no rclpy, no MuJoCo.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping


@dataclass(frozen=True)
class Judgement:
    """The verdict of one hold (:mod:`.hold_judge`): ``task`` judged; ``lifted``, ``held``,
    ``pressed`` (the functional part), ``fgs`` (all of it: a functional grasp); ``reason``:
    why it is not a functional grasp ("" when it is); ``min_lift_m`` (m, lowest lift of the
    tool's centre of mass over the hold), ``slip_m`` (m), ``contact_fraction`` (share of the
    hold with the functional finger on the part), ``held_s`` (s)."""

    task: str
    lifted: bool
    held: bool
    pressed: bool
    fgs: bool
    reason: str
    min_lift_m: float
    slip_m: float
    contact_fraction: float
    held_s: float

    def values(self) -> dict[str, object]:
        """Key-values for /diagnostics."""
        return {"judged_task": self.task, "lifted": self.lifted, "held": self.held,
                "pressed": self.pressed, "fgs": self.fgs, "judgement_reason": self.reason,
                "min_lift_m": round(self.min_lift_m, 4), "slip_m": round(self.slip_m, 4),
                "contact_fraction": round(self.contact_fraction, 3),
                "held_s": round(self.held_s, 2)}

    @classmethod
    def from_values(cls, values: Mapping[str, str]) -> "Judgement":
        """From the (string) key-values of a judgement report; ``ValueError`` when one is
        missing or malformed."""
        def flag(key: str) -> bool:
            if values.get(key) not in ("True", "False"):
                raise ValueError(f"judgement value {key}={values.get(key)!r} is not True/False")
            return values[key] == "True"

        def number(key: str) -> float:
            try:
                return float(values[key])
            except KeyError:
                raise ValueError(f"judgement lacks {key!r}") from None
            except ValueError:
                raise ValueError(f"judgement value {key}={values[key]!r} is not a number") from None

        return cls(values.get("judged_task", ""), flag("lifted"), flag("held"), flag("pressed"),
                   flag("fgs"), values.get("judgement_reason", ""), number("min_lift_m"),
                   number("slip_m"), number("contact_fraction"), number("held_s"))
