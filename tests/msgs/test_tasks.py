"""Task sentence parsing."""
from __future__ import annotations

import pytest

from mka_msgs_py.tasks import Task, parse_task


@pytest.mark.parametrize("text, expected", [
    ("Press Drill", Task("press", "drill")),
    ("press_drill", Task("press", "drill")),
    ("click  flashlight", Task("click", "flashlight")),
    ("Press Spray Bottle", Task("press", "spraybottle")),
    ("  hold-door_handle ", Task("hold", "doorhandle")),
])
def test_accepted_forms(text, expected):
    assert parse_task(text) == expected
    assert parse_task(text).name == f"{expected.affordance}_{expected.tool}"


def test_unknown_affordance_suggests_nearest():
    with pytest.raises(ValueError, match="unknown affordance 'pres'.*press"):
        parse_task("pres drill")


def test_unknown_tool_suggests_nearest():
    with pytest.raises(ValueError, match="unknown tool 'dril'.*drill"):
        parse_task("press dril")


@pytest.mark.parametrize("text", ["", "drill", "   "])
def test_too_short(text):
    with pytest.raises(ValueError, match="<affordance> <tool>"):
        parse_task(text)


def test_non_string():
    with pytest.raises(ValueError, match="must be a string"):
        parse_task(None)  # type: ignore[arg-type]

