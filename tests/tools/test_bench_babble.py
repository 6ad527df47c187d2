"""``tools/bench_babble.py``: rounds of the protocol loop and a whole babble, with their ratio."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_each_round_reports_both_rates_and_their_ratio(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.syspath_prepend(str(ROOT))  # tools/ runs from the repository root
    bench_babble = importlib.import_module("tools.bench_babble")
    assert bench_babble.main(["--rounds", "1", "--samples", "30", "--loop-samples", "20"]) == 0
    report = capsys.readouterr().out
    round_line = re.search(
        r"round 1: this checkout: protocol loop (\d+) samples/s; "
        r"babble ([\d.]+) s = (\d+) samples/s "
        r"\(dense [\d.]+, fixed [\d.]+, seen [\d.]+ mm\); ratio ([\d.]+)",
        report,
    )
    assert round_line is not None, report
    loop, seconds, rate, ratio = (float(g) for g in round_line.groups())
    assert rate == pytest.approx(30 / seconds, abs=0.5)
    assert ratio == pytest.approx(rate / loop, abs=0.01)
    assert (
        f"this checkout, medians of 1: protocol loop {loop:.0f} samples/s, babble {rate:.0f}"
        in report
    )


def test_a_baseline_checkout_runs_its_own_loop_and_babble_beside_this_one(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.syspath_prepend(str(ROOT))
    bench_babble = importlib.import_module("tools.bench_babble")
    argv = ["--rounds", "1", "--samples", "30", "--loop-samples", "20", "--baseline", str(ROOT)]
    assert bench_babble.main(argv) == 0
    report = capsys.readouterr().out
    present = re.search(r"round 1: this checkout: .* babble ([\d.]+) s", report)
    baseline = re.search(
        rf"round 1: baseline {re.escape(str(ROOT))}: protocol loop (\d+) samples/s; "
        r"babble ([\d.]+) s = \d+ samples/s \(dense [\d.]+, fixed [\d.]+, seen [\d.]+ mm\); "
        r"ratio [\d.]+; this checkout's babble ([\d.]+)x as fast",
        report,
    )
    assert present is not None and baseline is not None, report
    loop, before, speedup = (float(g) for g in baseline.groups())
    assert loop > 0
    assert speedup == pytest.approx(before / float(present.group(1)), abs=0.01)
    assert f"this checkout's babble {speedup:.2f}x as fast as the baseline's" in report


def test_a_baseline_that_is_not_a_checkout_is_named_in_the_error(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.syspath_prepend(str(ROOT))
    bench_babble = importlib.import_module("tools.bench_babble")
    with pytest.raises(RuntimeError, match=re.escape(str(tmp_path))):
        bench_babble.main(["--rounds", "1", "--samples", "3", "--baseline", str(tmp_path)])
