"""The compiled (C) warm solve of the periodic model (models/periodic/native.py).

Oracle: the interpreter.  The library is CasADi's C rendering of the same function (the
rootfinders as ``fast_newton``, the same Newton iteration), so every output and
derivative must equal the interpreter's to rounding; the cache, the switch and every
fallback are checked on a tiny function (a C build of a few lines takes well under a
second) and, without building, on the model; the model's own builds (tens of seconds
each) are slow tests.
"""

from __future__ import annotations

import math
import os
import stat
import time
from collections import OrderedDict
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import SteadyStateModel, native
from centripush.models.periodic import compiled as compiled_structures
from centripush.models.periodic.result import METRICS, PeriodicResult

needs_cc = pytest.mark.skipif(native.compiler() is None, reason="no C compiler")

#: every number of a result: the model's outputs and τ's bound when τ < T
FIELDS = (*METRICS, "time_constant_below")


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("CENTRIPUSH_CACHE", str(folder))
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "on")
    return folder


def _tiny(scale: float = 1.0) -> ca.Function:
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p")
    return ca.Function("tiny_native_test", [x, p], [ca.sin(x) * p * scale, ca.dot(x, x) / p])


def _broken_compiler(tmp_path: Path) -> Path:
    path = tmp_path / "broken-cc"
    path.write_text("#!/bin/sh\necho 'broken-cc: no such luck' >&2\nexit 3\n")
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return path


def test_switch_and_cache_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    for word, mode in [("0", "off"), ("off", "off"), ("1", "on"), ("ON", "on"), ("auto", "auto")]:
        monkeypatch.setenv("CENTRIPUSH_COMPILE", word)
        assert native.compile_mode() == mode
    monkeypatch.delenv("CENTRIPUSH_COMPILE")
    assert native.compile_mode() == "auto"
    monkeypatch.delenv("CENTRIPUSH_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert native.cache_dir() == tmp_path / "xdg" / "centripush"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert native.cache_dir() == Path.home() / ".cache" / "centripush"
    monkeypatch.setenv("CENTRIPUSH_CACHE", str(tmp_path / "mine"))
    assert native.cache_dir() == tmp_path / "mine"


@needs_cc
def test_build_is_cached_by_function_and_flags(
    cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fn = _tiny()
    build = native.Build(fn, wait=True)
    assert build.error is None and build.path is not None and not build.cached
    assert build.path.parent == cache and build.path.is_file()
    assert [p for p in cache.iterdir()] == [build.path]  # the temporary folder is gone
    lib = build.load()
    assert lib is not None
    x, p = np.array([0.3, -1.2, 2.5]), 1.7
    for got, want in zip(lib(x, p), fn(x, p), strict=True):
        np.testing.assert_allclose(np.array(got), np.array(want), rtol=1e-15, atol=0)
    again = native.Build(fn, wait=True)
    assert again.cached and again.path == build.path and again.seconds == 0.0
    # another function of the same name, or other flags: another library
    other = native.Build(_tiny(2.0), wait=True)
    assert other.path is not None and other.path != build.path
    monkeypatch.setattr(native, "FLAGS", (*native.FLAGS, "-O0"))
    flagged = native.Build(fn, wait=True)
    assert flagged.path is not None and flagged.path not in (build.path, other.path)


@needs_cc
def test_one_process_builds_the_others_wait(cache: Path) -> None:
    """A lock file held by another process: no second build; the library it leaves is
    taken from the cache, and a lock older than the build timeout is taken over."""
    fn = _tiny(3.0)
    first = native.Build(fn, wait=True)  # find the names, then start again
    assert first.path is not None
    lock = cache / f".{first.path.stem}.lock"
    first.path.unlink()
    lock.touch()  # "another process" is building
    waiting = native.Build(fn)
    assert not waiting.done() and waiting.path is None and waiting.error is None
    assert sorted(p.name for p in cache.iterdir()) == [lock.name]  # nothing built here
    lock.unlink()  # ... and gave up without a library
    assert waiting.done() and waiting.path is None
    assert waiting.error is not None and "left no library" in waiting.error
    lock.touch()
    waiting = native.Build(fn)
    lock.unlink()  # the other process finishes: its library appears, its lock goes
    other = native.Build(fn, wait=True)
    assert other.path == first.path and not other.cached
    assert waiting.done() and waiting.cached and waiting.path == first.path
    first.path.unlink()
    lock.touch()
    old = time.time() - 2 * native.BUILD_TIMEOUT
    os.utime(lock, (old, old))  # a stale lock (its process died): taken over
    stale = native.Build(fn, wait=True)
    assert stale.error is None and stale.path == first.path and not stale.cached
    assert [p.name for p in cache.iterdir()] == [first.path.name]  # lock released


def test_no_compiler_or_failed_build_leaves_no_library(
    cache: Path, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(native.shutil, "which", lambda name: None)
    none = native.Build(_tiny(), wait=True)
    assert none.path is None and none.error is not None and "no C compiler" in none.error
    assert none.load() is None
    monkeypatch.undo()
    monkeypatch.setenv("CENTRIPUSH_CACHE", str(cache))
    monkeypatch.setenv("CC", str(_broken_compiler(tmp_path)))
    failed = native.Build(_tiny(), wait=True)
    assert failed.path is None and failed.load() is None
    assert failed.error is not None and "exit 3" in failed.error and "no such luck" in failed.error
    assert not any(cache.iterdir())  # nothing half-built left behind


def _case(base: Case, k: float, b: float, w: float, mu: float) -> Case:
    return replace_dotted(
        base,
        {
            "manipulator.stiffness": k,
            "manipulator.damping": b,
            "actuator.speed": w,
            "platform.friction": mu,
        },
    )


def _chain(k: float, b: float, w: float) -> list[tuple[float, float, float]]:
    """Twenty new designs around (k, b, ω): k up to +38 %, ω ±0.1 %."""
    return [(k * (1 + 0.02 * i), b, w * (1 + 1e-3 * ((i % 3) - 1))) for i in range(20)]


def _fresh_model(case: Case) -> SteadyStateModel:
    compiled_structures._CACHE.structures = OrderedDict()  # no structure shared
    return SteadyStateModel(case)


def _assert_same(a: PeriodicResult, b: PeriodicResult, rel: float = 1e-12) -> None:
    assert a.status == b.status and a.mode_sequence == b.mode_sequence
    for name in FIELDS:
        u, v = getattr(a, name), getattr(b, name)
        assert (u is None) == (v is None), name
        if u is not None:
            assert math.isclose(u, v, rel_tol=rel, abs_tol=0.0), (name, u, v)
    assert a.switching_angles == pytest.approx(b.switching_angles, rel=rel, abs=0.0)
    assert a.derivatives.keys() == b.derivatives.keys()
    for metric, row in a.derivatives.items():
        scale = max((abs(t) for t in row.values() if math.isfinite(t)), default=0.0)
        for param, u in row.items():
            v = b.derivatives[metric][param]
            assert math.isnan(u) == math.isnan(v), (metric, param)
            if not math.isnan(u):
                assert abs(u - v) <= rel * max(abs(v), 1e-3 * scale), (metric, param, u, v)


def test_model_falls_back_to_the_interpreter(
    paper_platform: Case, cache: Path, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """Compilation off, or on with a compiler that fails: the interpreter's numbers."""
    points = _chain(131.6, 0.1, 900.0)
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "off")
    off = _fresh_model(paper_platform)
    assert off.structure is not None
    assert off.structure.compile(True) is None and off.structure.compiled == "interpreted"
    want = [off.solve(*q) for q in points]
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "on")
    monkeypatch.setenv("CC", str(_broken_compiler(tmp_path)))
    broken = _fresh_model(paper_platform)
    assert broken.structure is not None
    assert broken.structure.compiled.startswith("interpreted (the C compiler failed")
    for a, b in zip(want, [broken.solve(*q) for q in points], strict=True):
        _assert_same(a, b, rel=0.0)  # the same path: equal to the last bit
    assert not any(cache.iterdir())


#: three layouts: (slip+, slip-), (stick, slip+, slip-) and (slip+, slip-, stick)
LAYOUTS = [(50.0, 0.01, 1055.0, 0.3), (50.0, 0.01, 872.0, 0.3), (131.6, 0.1, 900.0, 0.4)]


@pytest.mark.slow
@needs_cc
@pytest.mark.parametrize(("k", "b", "w", "mu"), LAYOUTS)
def test_compiled_warm_solves_equal_the_interpreted(
    paper_platform: Case,
    cache: Path,
    monkeypatch: pytest.MonkeyPatch,
    k: float,
    b: float,
    w: float,
    mu: float,
) -> None:
    case = _case(paper_platform, k, b, w, mu)
    points = _chain(k, b, w)
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "off")
    interpreted = _fresh_model(case)
    want = [interpreted.solve(*q) for q in points]
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "on")
    fast = _fresh_model(case)  # its first solve builds the library and waits
    assert fast.structure is not None
    got = [fast.solve(*q) for q in points]
    assert fast.structure.compiled == "compiled"
    assert fast.rebuilds == interpreted.rebuilds
    assert all(r.ok for r in want)
    for a, c in zip(want, got, strict=True):
        _assert_same(a, c)
    # a structure of another model on the same layout finds the library on disk
    compiled_structures._CACHE.structures = OrderedDict()
    build = SteadyStateModel(case).structure
    assert build is not None and build.compiled == "compiled"
    assert [p.suffix for p in cache.iterdir()] == [".so"]


@pytest.mark.slow
@needs_cc
def test_auto_builds_in_the_background(
    paper_platform: Case, cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``auto``: after COMPILE_AFTER warm solves the build starts in a compiler process;
    the solves go on interpreted meanwhile and switch to the library once it is there."""
    case = _case(paper_platform, *LAYOUTS[0])
    points = _chain(*LAYOUTS[0][:3])
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "off")
    interpreted = _fresh_model(case)
    want = [interpreted.solve(*q) for q in points]
    monkeypatch.setenv("CENTRIPUSH_COMPILE", "auto")
    monkeypatch.setattr(native, "COMPILE_AFTER", 3)
    model = _fresh_model(case)
    struct = model.structure
    assert struct is not None
    got = [model.solve(*q) for q in points[:3]]
    assert struct.compiled == "building"
    build = struct.compile(True, wait=False)  # the build under way, not a second one
    assert build is not None and build.wait().error is None
    got += [model.solve(*q) for q in points[3:]]
    assert struct.compiled == "compiled"
    for a, c in zip(want, got, strict=True):
        _assert_same(a, c)
    assert build.path is not None and os.listdir(cache) == [build.path.name]
