"""How pilc behaves around the trials: the GIL released (another thread keeps running), Ctrl-C
(KeyboardInterrupt after the trial under way, nothing half-written) and `import pilc` quick."""

import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time

from pilc_package import import_pilc

pilc = import_pilc()


def test_another_thread_runs_during_the_trials():
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    try:
        pilc.run(case=1, jobs=1)
    finally:
        done.set()
        t.join()
    elapsed = time.monotonic() - start
    during = [x for x in ticks if start <= x <= start + elapsed]
    # Held GIL: the thread would get a tick in only every 5 ms switch interval at best while
    # the Rust code ran, and none at all in between; released, it ticks about every 1-2 ms.
    assert len(during) > 0.25 * elapsed / 0.001, (len(during), elapsed)


CHILD = textwrap.dedent(
    """
    import pathlib, sys, time
    import pilc
    out = pathlib.Path(sys.argv[1])
    started = []
    def progress(done, total):
        if done == 1:
            print("first trial done", flush=True)
            started.append(time.monotonic())
    import pilc._native as native
    try:
        native.run(case=1, fmu=str(pilc.fmu_path()), out=str(out), jobs=1, progress=progress)
    except KeyboardInterrupt:
        print(f"KeyboardInterrupt {time.monotonic():.6f}", flush=True)
        sys.exit(3)
    print("finished", flush=True)
    """
)


def test_ctrl_c_raises_keyboard_interrupt_within_a_trial_and_writes_nothing(tmp_path):
    # A long trial count, so that the signal certainly comes while trials run.
    out = tmp_path / "run"
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert child.stdout.readline().strip() == "first trial done"
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)
    assert child.returncode == 3, (stdout, stderr)
    assert stdout.startswith("KeyboardInterrupt"), stdout
    heard = float(stdout.split()[1])
    # Case 1's trials take well under a second each (all three methods on one thread); the
    # signal is heard within 50 ms and the run ends after the trial under way.
    assert heard - sent < 2.0, heard - sent
    # Nothing written: no run folder, no staging folder or lock beside it.
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())


def test_import_is_quick():
    # Warm: the files in the page cache, the bytecode compiled (as for a user's second import).
    subprocess.run([sys.executable, "-c", "import pilc"], check=True)
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import pilc"],
        capture_output=True,
        text=True,
        check=True,
    )
    line = next(x for x in out.stderr.splitlines() if x.rstrip().endswith("| pilc"))
    cumulative_us = int(line.split("|")[1])
    assert cumulative_us < 100_000, line
    assert "numpy" not in out.stderr and "pandas" not in out.stderr


def test_fmu_path_is_the_bundled_fmu(fmu_path):
    path = pilc.fmu_path()
    assert isinstance(path, pathlib.Path) and path.name == "BallScrewStage.fmu"
    assert path.read_bytes() == fmu_path.read_bytes()
