"""What a person sees: units and sizes as the README promises (issue 24)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from centripush.design.cli import main
from centripush.design.output import file_size, say_written
from centripush.design.reporting import reproduce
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


# -- one unit per kind in what the commands print (README: mN, µm, ms, rad/s, mm/s) ----------

#: the units a displayed quantity may carry, by kind: anything else of the kind is a second
#: unit (length has two kinds of its own: µm for compressions and gauges, mm for part sizes)
ALLOWED = {
    "time": {"ms"},
    "force": {"mN"},
    "mass": {"g"},
    "velocity": {"mm/s"},
    "length": {"µm", "mm"},
    "angular": {"rad/s", "deg/s"},
    "stiffness": {"N/m"},
    "damping": {"N s/m", "N·s/m"},  # one unit, two typographies
}
KIND_OF = {
    "s": "time", "ms": "time", "us": "time", "µs": "time",
    "N": "force", "mN": "force", "µN": "force",
    "kg": "mass", "g": "mass", "mg": "mass",
    "m/s": "velocity", "mm/s": "velocity", "µm/s": "velocity",
    "m": "length", "mm": "length", "µm": "length", "um": "length", "nm": "length",
    "rad/s": "angular", "deg/s": "angular",
    "N/m": "stiffness", "N s/m": "damping", "N·s/m": "damping",
}  # fmt: skip
_QUANTITY = re.compile(
    r"(?<![\w.])[-+−]?\d[\d.,]*(?:e[-+]?\d+)?\s?(" + "|".join(
        sorted(map(re.escape, KIND_OF), key=len, reverse=True)) + r")(?![\w/²³])"
)  # fmt: skip


def second_units(text: str) -> list[str]:
    """The displayed quantities of ``text`` whose unit is not the one of their kind."""
    return [
        m.group(0)
        for m in _QUANTITY.finditer(text)
        if m.group(1) not in ALLOWED[KIND_OF[m.group(1)]]
    ]


def test_the_scanner_finds_a_second_unit() -> None:
    assert second_units("tau 198 ms, then tau = 0.1992 s and mass = 1.026e-05 kg") == [
        "0.1992 s",
        "1.026e-05 kg",
    ]
    assert second_units("48 mN at 987.24 rad/s, L = 4.406 mm, t = 50 µm, v 0.2 mm/s") == []
    assert second_units("time column t_s, 2 × 3 periods, b = 0.1 N s/m, k = 100 N/m") == []


@pytest.mark.parametrize(
    "argv",
    [
        ["limits", "paper-platform"],
        ["periodic", "paper-platform"],
        ["simulate", "paper-platform", "--duration", "0.3"],
        ["optimise", "worked-example"],
        ["limits", "planar/paper-robot-planar"],
        ["simulate", "planar/paper-robot-planar", "--duration", "0.2"],
        ["identify", "identify-example", "design/cases/identify-example-trace.csv"],
        [
            "plan",
            "paper-platform",
            "--speeds",
            "930,1060",
            "--fit",
            "platform.friction,platform.mass",
        ],
    ],
    ids=lambda a: " ".join(a) if isinstance(a, list) else a,
)
def test_every_command_text_shows_one_unit_per_kind(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    cases = Path(__file__).parents[1] / "design/cases"
    root = cases.parents[1]
    rest = [str(root / a) if a.endswith(".csv") else a for a in argv[2:]]
    main([argv[0], str(cases / f"{argv[1]}.toml"), *rest])
    out, err = capsys.readouterr()
    assert second_units(out + err) == []


def test_reproduce_checks_its_out_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # issue 24: `reproduce --out FILE` failed only after 35-44 s of work
    def no_work(*_: object) -> None:
        raise AssertionError("the report was started before --out was checked")

    monkeypatch.setattr(reproduce, "reproduction_sections", no_work)
    target = tmp_path / "a-file"
    target.write_text("x")
    assert main(["reproduce", "--out", str(target)]) == 2
    assert "not a directory" in capsys.readouterr().err
