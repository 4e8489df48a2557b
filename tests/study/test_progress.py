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


def test_the_bar_shows_before_the_first_case_and_calls_back(tmp_path):
    """Issue 22 item 2: the bar is shown before the first case finishes (the first cases build
    the contact tables and compile: a minute on a fresh machine), with a note; run_study from
    Python takes a callable progress(done, total, failed), called after every case."""
    out = io.StringIO()
    calls = []
    p = Progress(5, already=1, stream=out, log_interval=0.0,
                 callback=lambda d, t, f: calls.append((d, t, f)))
    p.start("(compiling)")
    assert out.getvalue().splitlines()[0].startswith("[######") and "1/5 cases" in out.getvalue()
    assert "(compiling)" in out.getvalue() and calls == [(1, 5, 0)]
    p.update(failed=True)
    assert calls[-1] == (2, 5, 1)

    from railwear.study.pipeline import run_study
    from railwear.study.problems import builtin_study

    seen = []
    run_study(builtin_study("branin"), tmp_path / "b", workers=1,
              progress=lambda d, t, f: seen.append((d, t, f)))
    assert seen[0][0] == 0 and seen[-1][0] == seen[-1][1] > 10 and seen[-1][2] == 0
    assert [d for d, _t, _f in seen] == sorted(d for d, _t, _f in seen)
