"""What a person sees: units and sizes as the README promises (issue 24)."""

from __future__ import annotations

from pathlib import Path

import pytest

from centripush.design.output import file_size, say_written
from centripush.models.display import ROUNDING, UNITS, display_value, rounding_zero


@pytest.mark.parametrize(
    ("n", "text"), [(812, "812 B"), (4_100, "4.1 kB"), (33_200_000, "33.2 MB"), (2e9, "2 GB")]
)
def test_file_sizes_read_as_a_person_reads_them(n: int, text: str) -> None:
    assert file_size(int(n)) == text


def test_written_files_are_announced_on_stderr_with_their_size(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "timeseries.csv"
    f.write_bytes(b"x" * 2_500_000)
    say_written([f])
    out, err = capsys.readouterr()
    assert out == ""  # --json output stays one object on stdout
    assert err == f"centripush: wrote {f} (2.5 MB)\n"


def test_one_display_unit_per_kind() -> None:
    # a part's size in mm, a compression or gauge in µm; a yaw rate in deg/s
    assert display_value(4.406e-3, "dimension") == "4.406 mm"
    assert display_value(50e-6, "length") == "50 µm"
    assert display_value(1.026e-5, "mass") == "0.01026 g"
    assert display_value(0.1992, "time") == "199.2 ms"
    assert display_value(0.01, "yaw_rate") == "0.573 deg/s"
    assert UNITS["speed"] == ("rad/s", 1.0)


def test_rounding_level_is_zero_and_a_real_value_is_not() -> None:
    assert rounding_zero(-1.32e-22, 2.14e-4) == 0.0  # the planar free run's lateral speed
    assert rounding_zero(10 * ROUNDING * 2.14e-4, 2.14e-4) != 0.0
