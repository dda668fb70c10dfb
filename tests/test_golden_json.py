"""Every command's ``--json`` on the default design against documents recorded before a change.

The documents in ``data/golden/`` were recorded with the code before the package layout
moved (issue 15); the layout step must not change what any command prints. Timings and
the optimiser's executor are left out; floats must agree to 1e-9 relative (the same code
gives the same bits, but the BLAS thread count may move a refined last digit). When a
change is *meant* to change a number, re-record the document in the same commit and say
why in its message.
"""

from __future__ import annotations

import json
import math
import shlex
from pathlib import Path

import pytest
from helpers import runner

from amdesign.cli.app import app

GOLDEN = Path(__file__).parent / "data" / "golden"
COMMANDS = {
    "dh": "dh --json",
    "fk": "fk --config 0,35,-15 --degrees --json",
    "ik": "ik --target 0.4,0,0 --json",
    "size": "size --samples 3000 --json",
    "size_select": "size --config 0,35,-15 --degrees --samples 3000 --select --json",
    "statics": "statics --json",
    "simulate": "simulate --duration 1 --json",
    "workspace": "workspace --samples 3000 --json",
    "optimize": "optimize --grid 3 --samples 1500 --workers 1 --json",
}
RUN_INFO = {"wall_time_s", "executor"}
"""How a run went, not what it found: the time, and whether the pool ran in this process
(that depends on the BLAS thread environment of the test process)."""


def _diff(a, b, path: str = "$") -> list[str]:
    """Paths where two JSON values differ (floats to 1e-9 relative)."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = (set(a) | set(b)) - RUN_INFO
        out = []
        for k in sorted(keys):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'recorded' if k in a else 'now'}")
            else:
                out += _diff(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        pairs = enumerate(zip(a, b, strict=True))
        return [d for i, (x, y) in pairs for d in _diff(x, y, f"{path}[{i}]")]
    if isinstance(a, float) or isinstance(b, float):
        if isinstance(a, int | float) and isinstance(b, int | float) and math.isclose(
                a, b, rel_tol=1e-9, abs_tol=1e-12):
            return []
        return [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_json_matches_recorded(name: str) -> None:
    result = runner.invoke(app, shlex.split(COMMANDS[name]))
    assert result.exit_code == 0, result.output
    now = json.loads(result.stdout)
    recorded = json.loads((GOLDEN / f"{name}.json").read_text())
    assert _diff(recorded, now) == []


def test_diff_sees_a_change() -> None:
    changed = _diff({"a": [1.0, {"b": 2}]}, {"a": [1.0 + 1e-6, {"b": 2}]})
    assert changed == ["$.a[0]: 1.0 != 1.000001"]
    assert _diff({"wall_time_s": 1.0}, {"wall_time_s": 2.0}) == []
