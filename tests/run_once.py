"""What a test run builds once, however many pytest-xdist workers run its session fixtures."""

import fcntl
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def built_once(name: str, build) -> None:
    """Run ``build()`` once per test run. Under pytest-xdist every worker runs the session
    fixtures: the first worker to take build/.locks/<name>.lock builds, and the others wait for
    it and then find the run's stamp in the lock file (the run id all workers share). A build
    that raises leaves no stamp, so the next worker tries again and fails with the same error."""
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if run is None:
        build()
        return
    locks = ROOT / "build" / ".locks"
    locks.mkdir(parents=True, exist_ok=True)
    with open(locks / f"{name}.lock", "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)  # released when the file closes
        f.seek(0)
        if f.read() == run:
            return
        build()
        f.seek(0)
        f.truncate()
        f.write(run)


def tav_build(name: str, path: Path, *flags) -> Path:
    """``tav build [flags] -o path``, once per test run, as a user runs it."""
    tav = Path(sys.executable).parent / "tav"
    command = [str(tav), "build", *flags, "-o", str(path)]
    built_once(name, lambda: subprocess.run(command, check=True, cwd=ROOT))
    return path
