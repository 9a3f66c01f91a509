"""Ctrl-C in the middle of one long run, a comparison or a study: a child Python process
starts a run that would take a minute or more, says so on stdout, gets SIGINT, and must end
with KeyboardInterrupt within a small fraction of that time, returning nothing."""

import select
import signal
import subprocess
import sys
import time

import pytest

# The child: calibrates a 1 s run of the same set-up, prints the estimate of the long run's
# time, then starts it. Integration steps per period make each period expensive while the log
# (one row per period) stays small.
CHILD = r'''
import re, sys, time
import fuzzytrack as ft

kind = sys.argv[1]
text = ft.Scenario.load("robustness" if kind == "study" else "paper").source

def with_sim(duration):
    t = re.sub(r"(?m)^substeps = \d+", "substeps = 1000", text)
    return re.sub(r"(?m)^duration = [0-9.]+", f"duration = {duration}", t)

short = ft.Scenario.from_toml(with_sim(1.0))
start = time.monotonic()
short.run("FLC")
per_second = time.monotonic() - start
DURATION = 300.0
long = ft.Scenario.from_toml(with_sim(DURATION))
result = None
print("running", per_second * DURATION, flush=True)
if kind == "run":
    result = long.run("FLC")
elif kind == "compare":
    result = long.compare()
else:
    result = ft.Study(long, trials=2).run(jobs=1)
print("finished", result, flush=True)
'''


@pytest.mark.parametrize("kind", ["run", "compare", "study"])
def test_ctrl_c_interrupts_a_long_computation(kind, root):
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, kind],
        cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        # Wait for the child to start the long run (bounded: the calibration takes seconds).
        ready, _, _ = select.select([child.stdout], [], [], 120.0)
        assert ready, "the child did not start its run"
        line = child.stdout.readline().split()
        assert line and line[0] == "running", (line, child.stderr.read() if child.poll() is not None else "")
        estimate = float(line[1])
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        # A bound far above the poll interval (1024 periods, well under a second here) and far
        # below the run's own time: it ended because of the signal, not because it finished.
        bound = min(30.0, estimate / 4)
        assert estimate > 20.0, f"the long run would take only {estimate:.1f} s: not a test"
        out, err = child.communicate(timeout=bound)
        elapsed = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert elapsed < bound
    # Python ends on an uncaught KeyboardInterrupt by re-raising SIGINT.
    assert child.returncode == -signal.SIGINT, (child.returncode, err)
    assert err.rstrip().endswith("KeyboardInterrupt"), err
    assert "finished" not in out
