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
        r"round 1: protocol loop (\d+) samples/s; babble ([\d.]+) s = (\d+) samples/s "
        r"\(dense [\d.]+, fixed [\d.]+, seen [\d.]+ mm\); ratio ([\d.]+)",
        report,
    )
    assert round_line is not None, report
    loop, seconds, rate, ratio = (float(g) for g in round_line.groups())
    assert rate == pytest.approx(30 / seconds, abs=0.5)
    assert ratio == pytest.approx(rate / loop, abs=0.01)
    assert f"medians of 1: protocol loop {loop:.0f} samples/s, babble {rate:.0f}" in report
