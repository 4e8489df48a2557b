"""Progress bar: counts, rate and time left."""

from __future__ import annotations

import io

from railwear.study.progress import Progress, format_duration


def test_format_duration():
    assert format_duration(3725) == "1:02:05"
    assert format_duration(float("nan")) == "--:--"


def test_progress_lines_count_cases_and_failures():
    out = io.StringIO()  # not a terminal: one line per update at most every log_interval
    p = Progress(10, already=4, stream=out, log_interval=0.0)
    p.update()
    p.update(failed=True)
    lines = out.getvalue().splitlines()
    assert len(lines) == 2
    assert lines[-1].startswith("[##################............] 6/10 cases (1 failed)")
    assert "cases/s" in lines[-1] and "left " in lines[-1]
    for _ in range(4):
        p.update()
    assert out.getvalue().splitlines()[-1].endswith("left 0:00:00")
