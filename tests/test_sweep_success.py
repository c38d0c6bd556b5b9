"""A sweep's success rates count an episode only when it neither falls nor stalls."""

from __future__ import annotations

from freegait.sweep import load_sweep
from freegait.sweep.grid import expand
from freegait.sweep.summary import summarize, summary_markdown
from sweep_texts import base

SWEEP = """
[success]
distance_m = 0.2
no_fall = false
not_stalled = false
""" + base(0.5) + """[axes]
"terrain.seed" = { range = 4 }
"""


def test_falls_and_stalls_fail_even_when_the_sweep_file_waives_them() -> None:
    spec = load_sweep(SWEEP)
    episodes = expand(spec)
    ok = {"falls": 0, "stalled": False, "distance_m": 0.5}
    records = {
        episodes[0].id: {"metrics": ok},
        episodes[1].id: {"metrics": ok | {"falls": 1}},
        episodes[2].id: {"metrics": ok | {"stalled": True}},
        episodes[3].id: {"metrics": ok | {"distance_m": 0.1}},  # the sweep's own criterion
    }
    summary = summarize(spec, episodes, records)
    assert summary["successes"] == 1
    assert summary["cells"][0]["success_rate"] == 0.25
    assert "Success: no fall, not stalled, distance >= 0.2 m." in summary_markdown(summary)
