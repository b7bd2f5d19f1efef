"""fracnet.progress: progress lines of long Python loops, with a clock the test moves."""

from __future__ import annotations

import pytest

from fracnet import progress
from fracnet.progress import LoopProgress, duration, loop_progress, show_progress, track


class Clock:
    """A clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def loop(total: int, **kw) -> tuple[LoopProgress, Clock, list[str]]:
    clock, lines = Clock(), []
    return LoopProgress("frames", total, write=lines.append, clock=clock, **kw), clock, lines


def test_at_most_one_line_per_every_seconds():
    """100 items, one every 1 s, every = 20 s: a line at 20, 40, 60, 80 s and the last."""
    p, clock, lines = loop(100)
    for k in range(100):
        clock.now = k + 1.0
        p.step()
    p.close()
    assert len(lines) == 5, lines
    assert lines[0] == "[frames] 20/100 (20 %), ~80 s left, elapsed 20 s"
    assert lines[-1] == "[frames] 100/100 (100 %), done in 100 s"


def test_remaining_time_is_elapsed_times_work_left_over_work_done():
    p, clock, lines = loop(8, every=5.0)
    clock.now = 10.0
    p.step(2)  # 2 of 8 in 10 s: 6 more take 30 s
    assert p.remaining() == pytest.approx(30.0)
    assert lines == ["[frames] 2/8 (25 %), ~30 s left, elapsed 10 s"]
    assert loop(8)[0].remaining() is None  # nothing done yet: no estimate


def test_weights_set_the_remaining_time_and_reused_items_cost_nothing():
    p, clock, lines = loop(3, total_weight=10.0, every=1.0)
    clock.now = 20.0
    p.step(weight=2.0)  # 2 of 10 in 20 s: the other 8 take 80 s
    assert p.remaining() == pytest.approx(80.0)
    p.step(weight=4.0, timed=False)  # a recorded result: 4 units fewer to do, none done
    assert p.remaining() == pytest.approx(40.0)
    with pytest.raises(ValueError, match="weight: required"):
        p.step()


def test_a_note_always_shows_and_the_last_item_ends_the_loop():
    p, clock, lines = loop(2)
    clock.now = 1.0
    p.step(note="s0: strength 150 MPa (1 s)")
    clock.now = 2.0
    p.step(note="s1: strength 148 MPa (1 s)")
    p.close()  # the last line already said done
    assert lines == [
        "[frames] 1/2 (50 %) s0: strength 150 MPa (1 s), ~1 s left, elapsed 1 s",
        "[frames] 2/2 (100 %) s1: strength 148 MPa (1 s), done in 2 s",
    ]


def test_a_short_quiet_loop_stays_silent():
    p, clock, lines = loop(10)
    for k in range(10):
        clock.now = 0.5 * (k + 1)
        p.step()
    p.close()
    assert lines == []


def test_a_loop_that_stops_early_gets_a_final_line():
    """A search of at most 9 evaluations that converges after 3."""
    p, clock, lines = loop(9)
    for k in range(3):
        clock.now = 30.0 * (k + 1)
        p.step()
    p.close("converged")
    p.close("twice")  # once only
    assert lines[-1] == "[frames] 3/9 (33 %) converged, done in 90 s"
    assert len(lines) == 4


def test_disabled_counts_but_writes_nothing():
    p, clock, lines = loop(4, enabled=False)
    clock.now = 100.0
    p.step(note="x")
    p.close("y")
    assert lines == [] and p.done == 1 and p.status().startswith("1/4 (25 %)")


def test_bad_arguments_name_the_field():
    for kw, field in (({"total": -1}, "total"), ({"total": 2.5}, "total"),
                      ({"total": 1, "every": 0}, "every"),
                      ({"total": 1, "total_weight": float("nan")}, "total_weight")):  # fmt: skip
        with pytest.raises(ValueError, match=field):
            LoopProgress("x", **kw)
    with pytest.raises(ValueError, match="n: "):
        LoopProgress("x", 1).step(-1)


def test_loop_progress_and_track_follow_show_progress(monkeypatch):
    monkeypatch.setattr(progress, "_SETTINGS", {"enabled": False, "every": 20.0})
    assert not loop_progress("x", 3).enabled
    show_progress(every=5.0)
    p = loop_progress("x", 3)
    assert p.enabled and p.every == 5.0
    clock, lines = Clock(), []
    tracked = LoopProgress("t", 3, write=lines.append, clock=clock, every=1.0)
    out = []
    for item in track(["a", "b", "c"], "t", progress=tracked):
        clock.now += 2.0
        out.append(item)
    assert out == ["a", "b", "c"] and tracked.done == 3
    assert lines[-1] == "[t] 3/3 (100 %), done in 6 s"


def test_duration_reads_like_the_lammps_progress_lines():
    assert [duration(s) for s in (42, 210, 9000, float("nan"))] == ["42 s", "3.5 min", "2.5 h", "?"]
