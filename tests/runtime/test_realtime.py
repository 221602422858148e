"""Preparing a station's process for its loop: frozen heap, SCHED_FIFO or a reason why not."""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import textwrap

import pytest

from handsdvi.errors import DataError
from handsdvi.runtime.realtime import prepare_realtime, set_fifo

pytestmark = pytest.mark.skipif(
    not hasattr(os, "sched_setscheduler"), reason="no sched_setscheduler on this platform"
)


def _run(code: str) -> str:
    r = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_normal_policy_still_freezes_the_heap() -> None:
    try:
        out = prepare_realtime(None)
        assert out["policy"] == "normal" and out["priority"] is None
        assert out["frozen"] > 1000 and gc.get_freeze_count() == out["frozen"]
        assert os.sched_getscheduler(0) == os.SCHED_OTHER
    finally:
        gc.unfreeze()


def test_fifo_for_the_loop_and_for_threads_created_after() -> None:
    probe = _run(
        """
        import os
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
        except OSError:
            print("refused")
        """
    )
    if probe == "refused":
        pytest.skip("this machine does not allow SCHED_FIFO")
    out = _run(
        """
        import os, threading
        from handsdvi.runtime.realtime import prepare_realtime, set_fifo
        assert set_fifo(40) is None
        seen = []
        t = threading.Thread(target=lambda: seen.append(os.sched_getparam(0).sched_priority))
        t.start(); t.join()
        rep = prepare_realtime(50)
        print(rep["policy"], rep["priority"], os.sched_getparam(0).sched_priority, seen[0],
              os.sched_getscheduler(0) == os.SCHED_FIFO)
        """
    )
    assert out.split() == ["fifo", "50", "50", "40", "True"]


def test_refused_without_the_privilege_says_how_to_grant_it() -> None:
    out = _run(
        """
        import os, resource
        from handsdvi.runtime.realtime import prepare_realtime, set_fifo
        resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))
        if os.getuid() == 0:
            os.setuid(65534)  # nobody: no CAP_SYS_NICE
        print(set_fifo(10))
        rep = prepare_realtime(50)
        print(rep["policy"], rep["priority"], rep["frozen"] > 0)
        """
    )
    note, rep = out.splitlines()
    assert "SCHED_FIFO refused" in note and "rtprio" in note
    assert rep.split() == ["normal", "None", "True"]


@pytest.mark.parametrize("priority", [0, 100, 2.5, -1])
def test_bad_priority(priority: object) -> None:
    with pytest.raises(DataError, match="expected an integer in 1-99"):
        set_fifo(priority)  # type: ignore[arg-type]
    with pytest.raises(DataError, match="expected an integer in 1-99"):
        prepare_realtime(priority)  # type: ignore[arg-type]
