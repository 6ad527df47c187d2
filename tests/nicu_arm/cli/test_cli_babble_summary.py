"""babble's closing lines name skipped samples and faults in words, never as class names."""

from __future__ import annotations

from nicu_arm.cli.babble import format_faults, format_skipped, plain_words


def test_error_classes_and_fault_kinds_read_as_words() -> None:
    assert plain_words("MarkerNotSeenError") == "marker not seen"
    assert plain_words("BusTimeoutError") == "bus timeout"
    assert plain_words("bus_gave_up") == "bus gave up"
    assert plain_words("cool_down") == "cool down"


def test_a_camera_run_reports_unseen_markers_as_skipped_not_as_faults() -> None:
    counts = {"skipped_MarkerNotSeenError": 9, "power_loss": 0, "cool_down": 0}
    assert format_skipped(counts) == "9 (marker not seen 9)"
    assert format_faults(counts) == "none"


def test_skipped_samples_are_summed_over_their_causes_and_faults_listed_apart() -> None:
    counts = {
        "skipped_LoadLimitError": 8,
        "skipped_MoveTimeoutError": 1,
        "bus_timeout": 3,
        "bus_recovered": 3,
        "power_loss": 0,
    }
    assert format_skipped(counts) == "9 (load limit 8, move timeout 1)"
    assert format_faults(counts) == "bus recovered 3, bus timeout 3"
    assert format_skipped({"power_loss": 0}) == "none"
