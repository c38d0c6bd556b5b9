"""The per-tick log: optional debugging arrays and events, recorded, saved and loaded."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from freegait.log import EVENT_KINDS, PHASE_CODES, EpisodeLog, LogRecorder


def base_row(k: int, n: int = 4) -> dict:
    return {
        "time": 0.01 * (k + 1), "body_xyz": np.array([0.01 * k, 0.0, 0.1]),
        "body_rpy": np.zeros(3), "com_xyz": np.array([0.01 * k, 0.0, 0.09]),
        "feet_in_world": np.full((n, 3), float(k)), "contact": np.ones(n, bool),
        "stance": np.ones(n, bool), "margin": 0.05, "fallen": False, "violation": False,
        "command_index": 0, "steps": k, "retries": 0, "escapes": 0, "escaping": False,
    }


def test_old_style_records_build_the_same_arrays_and_no_optional_ones(tmp_path: Path) -> None:
    rec = LogRecorder()
    for k in range(5):
        rec.record(**base_row(k))
    log = rec.build({"leg_names": ["a", "b", "c", "d"]})
    assert log.steps.dtype == np.int64 and list(log.steps) == [0, 1, 2, 3, 4]
    assert log.feet_in_world.shape == (5, 4, 3)
    assert log.phase is None and log.joint_targets is None and log.catches is None
    assert len(log.events) == 0
    log.save(tmp_path / "log.npz")
    with np.load(tmp_path / "log.npz") as data:
        assert "phase" not in data and "joints_measured" not in data
    back = EpisodeLog.load(tmp_path / "log.npz")
    np.testing.assert_array_equal(back.feet_in_world, log.feet_in_world)
    assert back.phase is None and len(back.events) == 0


def test_optional_arrays_and_events_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    rec = LogRecorder()
    names = ["support", "lift", "transfer", "lower"]
    targets = rng.normal(size=(6, 4, 3))
    for k in range(6):
        events = [(0.01 * (k + 1), k % 4, "refusal")] if k % 2 else []
        if k == 3:
            events.append((0.035, -1, "escape"))
        rec.record(
            **base_row(k), events=events,
            phase=[names[(k + i) % 4] for i in range(4)],
            foot_targets_in_body=targets[k], joint_targets=targets[k] * 2,
            joints_measured=targets[k] * 3, catches=k // 2, aborts=k // 3,
        )
    log = rec.build({})
    assert log.phase.dtype == np.int8 and log.phase.shape == (6, 4)
    assert [PHASE_CODES[names[(2 + i) % 4]] for i in range(4)] == list(log.phase[2])
    np.testing.assert_array_equal(log.joints_measured, targets * 3)
    assert list(log.catches) == [0, 0, 1, 1, 2, 2] and list(log.aborts) == [0, 0, 0, 1, 1, 1]
    # Events in time order: the escape at 0.035 s falls between refusals at 0.02 and 0.04.
    assert list(log.events["kind"]) == ["refusal", "escape", "refusal", "refusal"]
    assert list(log.events["leg"]) == [1, -1, 3, 1]
    np.testing.assert_allclose(log.events["time"], [0.02, 0.035, 0.04, 0.06])
    log.save(tmp_path / "log.npz")
    back = EpisodeLog.load(tmp_path / "log.npz")
    for name in ("phase", "foot_targets_in_body", "joint_targets", "joints_measured",
                 "catches", "aborts"):
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name))
    np.testing.assert_array_equal(back.events, log.events)
    assert list(back.events_of("refusal", leg=1)["time"]) == pytest.approx([0.02, 0.06])
    # The file needs no pickling to read.
    with np.load(tmp_path / "log.npz", allow_pickle=False) as data:
        assert data["events"].dtype.names == ("time", "leg", "kind")


def test_phase_codes_given_as_numbers_are_kept() -> None:
    rec = LogRecorder()
    rec.record(**base_row(0), phase=np.array([0, 1, 2, 3]))
    assert list(rec.build({}).phase[0]) == [0, 1, 2, 3]


@pytest.mark.parametrize(
    ("extra", "message"),
    [({"phase": ["support", "flying", "lift", "lower"]}, "phase: unknown phase 'flying'"),
     ({"events": [(0.0, 1, "jump")]}, "events: unknown kind 'jump'"),
     ({"joint_angles": np.zeros((4, 3))}, "record: unknown field 'joint_angles'")],
)
def test_bad_fields_name_the_field(extra: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        LogRecorder().record(**base_row(0), **extra)


def test_optional_fields_on_some_ticks_only_are_refused() -> None:
    rec = LogRecorder()
    rec.record(**base_row(0), catches=0)
    with pytest.raises(ValueError, match=r"\['catches'\] must be given on every tick"):
        rec.record(**base_row(1))
    rec = LogRecorder()
    rec.record(**base_row(0))
    with pytest.raises(ValueError, match="every tick or on none"):
        rec.record(**base_row(1), aborts=1)


def test_event_kinds_cover_what_a_debugger_needs() -> None:
    assert set(EVENT_KINDS) == {"lift", "touchdown", "return", "refusal", "catch", "abort",
                                "escape", "restep", "deadlock", "righting", "reach"}


def _row(n: int = 6, t: float = 0.0) -> dict[str, Any]:
    return dict(
        time=t, body_xyz=np.zeros(3), body_rpy=(0.0, 0.1, 0.2), com_xyz=np.ones(3),
        feet_in_world=np.full((n, 3), t), contact=np.ones(n, bool), stance=np.ones(n, bool),
        margin=0.05, fallen=False, violation=False, command_index=0, steps=int(t),
        retries=0, escapes=0, escaping=False,
    )


def test_recorder_grows_past_its_capacity_and_keeps_every_tick() -> None:
    recorder = LogRecorder(capacity=3)
    for k in range(10):
        recorder.record(**_row(t=float(k)), catches=k, phase=["support"] * 6)
    log = recorder.build({})
    assert log.n_ticks == 10
    assert log.time.tolist() == [float(k) for k in range(10)]
    assert log.feet_in_world.shape == (10, 6, 3) and log.feet_in_world[7, 2, 1] == 7.0
    assert log.steps.dtype == np.int64 and log.contact.dtype == bool
    assert log.catches is not None and log.catches.tolist() == list(range(10))
    assert log.phase is not None and log.phase.dtype == np.int8


def test_recorder_refuses_a_tick_of_another_shape_and_keeps_nothing_of_it() -> None:
    recorder = LogRecorder()
    recorder.record(**_row())
    bad = _row()
    bad["feet_in_world"] = np.zeros((5, 3))
    with pytest.raises(ValueError, match="feet_in_world"):
        recorder.record(**bad)
    recorder.record(**_row(t=1.0))
    log = recorder.build({})
    assert log.time.tolist() == [0.0, 1.0] and log.body_xyz.shape == (2, 3)


def test_the_log_format_page_names_every_event_kind() -> None:
    page = (Path(__file__).resolve().parent.parent / "docs" / "scenarios.md").read_text()
    section = page[page.index("`events` is a structured array"):]
    section = section[: section.index("events_of")]
    assert [k for k in EVENT_KINDS if f"`{k}`" not in section] == []
