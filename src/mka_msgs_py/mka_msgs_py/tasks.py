"""Task sentences such as ``"Press Drill"`` parsed to an (affordance, tool) pair."""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Sequence

from .contract import AFFORDANCES, TOOLS


@dataclass(frozen=True)
class Task:
    """A functional grasp task: an FAH affordance applied to an FAH tool."""

    affordance: str
    tool: str

    @property
    def name(self) -> str:
        """Normalised ``<affordance>_<tool>`` form, e.g. ``press_drill``."""
        return f"{self.affordance}_{self.tool}"


def _closest(word: str, valid: Sequence[str]) -> str:
    near = difflib.get_close_matches(word, valid, n=3, cutoff=0.5)
    return ", ".join(near) if near else ", ".join(valid)


def parse_task(text: str, affordances: Sequence[str] = AFFORDANCES,
               tools: Sequence[str] = TOOLS) -> Task:
    """Parse ``"Press Drill"``, ``"press_drill"`` or ``"click  spray bottle"``.

    The first word is the affordance; the remaining words, joined without
    separators, are the tool. Raises ``ValueError`` naming the nearest valid
    words when either part is unknown.
    """
    if not isinstance(text, str):
        raise ValueError(f"task must be a string, got {type(text).__name__}")
    words = [w for w in re.split(r"[\s_\-]+", text.strip().lower()) if w]
    if len(words) < 2:
        raise ValueError(f"task {text!r} must be '<affordance> <tool>', e.g. 'press drill'")
    affordance, tool = words[0], "".join(words[1:])
    if affordance not in affordances:
        raise ValueError(f"unknown affordance {affordance!r} in task {text!r}; "
                         f"did you mean: {_closest(affordance, affordances)}")
    if tool not in tools:
        raise ValueError(f"unknown tool {tool!r} in task {text!r}; "
                         f"did you mean: {_closest(tool, tools)}")
    return Task(affordance, tool)
