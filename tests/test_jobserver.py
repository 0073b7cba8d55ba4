"""The job server (eyebench.jobserver): a local run's jobs fork from one warm process.

What a job must see in the child is what it would see in its own process (its directory,
environment, ``sys.path``, standard streams, exit status); a job runs in its own process
whenever there is no server for it; no child outlives its job's script, and no server outlives
its ``snakemake`` process or runs code older than the sources. That the pipeline's results are
the same with and without the server: ``tests/test_reliability_pipeline.py``.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from eyebench import jobserver

TESTS = Path(__file__).resolve().parent
WAIT_S = 30.0


def _wait(predicate, what: str, timeout: float = WAIT_S) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.02)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _serve_code(
    folder: str, parent: int, preload=(), root: Path | None = None, warm: bool = False
) -> str:
    return textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        sys.path.insert(0, {str(TESTS)!r})
        from _jobserver_jobs import job
        from eyebench.jobserver import serve
        serve({folder!r}, {parent}, job=job, preload={tuple(preload)!r},
              root=Path({str(root or jobserver._PACKAGE)!r}), warm_code_hashes={warm!r})
        """
    )


def _start(
    folder: str,
    preload=(),
    root: Path | None = None,
    parent: int | None = None,
    warm: bool = False,
):
    env = dict(os.environ, JE_ARROW_MALLOC_CONF="background_thread:false")
    env.pop(jobserver.ENV, None)
    return subprocess.Popen(
        [sys.executable, "-c", _serve_code(folder, parent or os.getpid(), preload, root, warm)],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.fixture
def server(monkeypatch):
    """A server of the test jobs; its process and folder (the job's env names it)."""
    folder = tempfile.mkdtemp(prefix="eyebench-test-")
    proc = _start(folder)
    sock = os.path.join(folder, "sock")
    _wait(lambda: os.path.exists(sock) or proc.poll() is not None, "the server")
    assert proc.poll() is None, proc.stderr.read()
    monkeypatch.setenv(jobserver.ENV, f"{socket.gethostname()}:{sock}")
    yield proc, folder
    proc.terminate()
    proc.wait(timeout=WAIT_S)


@pytest.mark.parametrize("value", [None, "off", "another-host:/tmp/x/sock", "HOST:/nonexistent/s"])
def test_without_a_server_for_this_host_nothing_is_sent(monkeypatch, tmp_path, value):
    """No variable, ``off``, another host's server, or no socket: the job runs in its process."""
    if value is None:
        monkeypatch.delenv(jobserver.ENV, raising=False)
    else:
        monkeypatch.setenv(jobserver.ENV, value.replace("HOST", socket.gethostname()))
    out = tmp_path / "out.json"
    assert jobserver.submit({"out": str(out)}) is None
    assert not out.exists()


def test_a_job_runs_in_a_child_with_the_jobs_directory_environment_and_path(
    server, tmp_path, monkeypatch
):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("EYEBENCH_TEST_VALUE", "42")
    monkeypatch.syspath_prepend(str(tmp_path / "entry"))
    out = tmp_path / "out.json"
    assert jobserver.submit({"out": str(out), "path_entry": str(tmp_path / "entry")}) == 0
    seen = json.loads(out.read_text())
    assert seen["pid"] not in (os.getpid(), server[0].pid)
    assert seen["cwd"] == str(work)
    assert seen["env"] == "42"
    assert seen["path_has"] is True


def test_the_child_writes_to_the_scripts_own_streams(server, tmp_path, capfd):
    assert jobserver.submit({"out": str(tmp_path / "o.json"), "print": "from-the-child"}) == 0
    captured = capfd.readouterr()
    assert "from-the-child" in captured.out
    assert "from-the-child" in captured.err


def test_the_exit_status_and_traceback_are_the_jobs(server, tmp_path, capfd):
    out = str(tmp_path / "o.json")
    assert jobserver.submit({"out": out, "raise": "the-job-failed"}) == 1
    err = capfd.readouterr().err
    assert "RuntimeError: the-job-failed" in err
    assert jobserver.submit({"out": out, "exit": 3}) == 3
    assert jobserver.submit({"out": out}) == 0  # the server still serves after failures


@pytest.mark.parametrize("warm", [True, False])
def test_a_warm_server_has_parsed_the_sources_so_a_childs_code_hash_parses_none(
    monkeypatch, tmp_path, warm
):
    """With ``warm_code_hashes`` (the workflow's server) a job's code hash parses no file.

    The hash is the one computed in a process of its own. Without the warm-up the child parses
    the modules itself: the count is what the test measures.
    """
    from eyebench._code import code_sha256

    folder = tempfile.mkdtemp(prefix="eyebench-test-")
    proc = _start(folder, warm=warm)
    sock = os.path.join(folder, "sock")
    try:
        _wait(lambda: os.path.exists(sock) or proc.poll() is not None, "the server")
        assert proc.poll() is None, proc.stderr.read()
        monkeypatch.setenv(jobserver.ENV, f"{socket.gethostname()}:{sock}")
        out = tmp_path / "out.json"
        module = "eyebench.study.triangulation"
        assert jobserver.submit({"out": str(out), "code_hash": module}) == 0
        seen = json.loads(out.read_text())
    finally:
        proc.terminate()
        proc.wait(timeout=WAIT_S)
    assert seen["hash"] == code_sha256(module)
    if warm:
        assert seen["parsed"] == 0
    else:
        assert seen["parsed"] > 10  # the study, the paper, scenes, baselines, ... each parsed


def _sleeping_job(out: Path):
    """A job script (a subprocess) whose child sleeps: the script and the child's pid."""
    client = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from eyebench import jobserver; "
            f"jobserver.exit_with(jobserver.submit({{'out': {str(out)!r}, 'sleep': 120}}))",
        ]
    )
    _wait(lambda: out.exists() and out.stat().st_size > 0, "the child")
    return client, json.loads(out.read_text())["pid"]


def test_a_child_whose_script_dies_is_terminated(server, tmp_path):
    """SIGKILL to the job's script (nothing can be passed on): the server ends its child."""
    out = tmp_path / "o.json"
    client, child = _sleeping_job(out)
    assert _alive(child)
    client.kill()
    client.wait(timeout=WAIT_S)
    _wait(lambda: not _alive(child), "the child to end")
    time.sleep(2 * jobserver.POLL_S)  # the server has reaped the child by now
    assert server[0].poll() is None, "the server ended with the child"
    assert jobserver.submit({"out": str(out)}) == 0  # and serves the next job


def test_a_signal_to_the_script_reaches_the_child(server, tmp_path):
    """SIGTERM to the job's script is passed on: the child ends, the script reports it."""
    client, child = _sleeping_job(tmp_path / "o.json")
    client.send_signal(signal.SIGTERM)
    # ended by the child's signal (or, if the signal came before the script passed signals on,
    # by its own; then the server ends the child when the connection closes)
    assert client.wait(timeout=WAIT_S) == -signal.SIGTERM
    _wait(lambda: not _alive(child), "the child to end")


def test_the_server_refuses_jobs_once_the_sources_change_and_stops(tmp_path, monkeypatch):
    """An edit of the package while a server runs: the next job runs in its own process."""
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "a.py").write_text("x = 1\n")
    folder = tempfile.mkdtemp(prefix="eyebench-test-")
    proc = _start(folder, root=root)
    sock = os.path.join(folder, "sock")
    _wait(lambda: os.path.exists(sock) or proc.poll() is not None, "the server")
    monkeypatch.setenv(jobserver.ENV, f"{socket.gethostname()}:{sock}")
    try:
        out = tmp_path / "o.json"
        assert jobserver.submit({"out": str(out)}) == 0
        out.unlink()
        (root / "a.py").write_text("x = 22\n")
        assert jobserver.submit({"out": str(out)}) is None
        assert not out.exists()
        assert proc.wait(timeout=WAIT_S) == 0
        assert not os.path.exists(folder)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_the_server_ends_with_its_parent(tmp_path):
    """The ``snakemake`` process gone (here: any parent), the server ends and cleans up."""
    folder = tempfile.mkdtemp(prefix="eyebench-test-")
    parent = subprocess.run(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                f"""
                import os, subprocess, sys, time
                code = {_serve_code(folder, 0)!r}.replace(", 0, job=", f", {{os.getpid()}}, job=")
                p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL)
                while not os.path.exists({os.path.join(folder, "sock")!r}):
                    time.sleep(0.02)
                print(p.pid)
                """
            ),
        ],
        capture_output=True,
        text=True,
        timeout=WAIT_S,
    )
    assert parent.returncode == 0, parent.stderr
    pid = int(parent.stdout.split()[-1])
    _wait(lambda: not os.path.exists(folder), "the server to clean up")
    _wait(lambda: not _alive(pid), "the server to end")


def test_a_server_with_a_second_thread_does_not_serve(tmp_path):
    """Forking a process with a second thread is unsafe: the server says so and ends."""
    (tmp_path / "starts_a_thread.py").write_text(
        "import threading, time\n"
        "threading.Thread(target=time.sleep, args=(60,), daemon=True).start()\n"
    )
    folder = tempfile.mkdtemp(prefix="eyebench-test-")
    code = _serve_code(folder, os.getpid(), preload=("starts_a_thread",))
    code = f"import sys; sys.path.insert(0, {str(tmp_path)!r})\n" + code
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=WAIT_S
    )
    assert run.returncode == 0
    assert "cannot fork safely" in run.stderr
    assert not os.path.exists(folder)


def test_start_and_stop(monkeypatch):
    """The real server: its imports leave one thread; start sets the address, stop cleans up."""
    monkeypatch.delenv(jobserver.ENV, raising=False)
    assert jobserver.start(enabled=False) is None
    monkeypatch.setenv(jobserver.ENV, "off")
    assert jobserver.start() is None
    monkeypatch.delenv(jobserver.ENV)
    address = jobserver.start()
    try:
        assert address is not None, "the server did not start"
        host, _, sock = address.partition(":")
        assert host == socket.gethostname()
        assert os.environ[jobserver.ENV] == address
        assert os.path.exists(sock)
        server = jobserver._server
    finally:
        jobserver.stop()
    assert jobserver.ENV not in os.environ
    assert server.poll() is not None
    assert not os.path.exists(os.path.dirname(sock))


def test_start_removes_the_folders_that_killed_runs_left(tmp_path):
    """A run killed by SIGKILL cannot clean up; the next start removes its folder, not others."""
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    stale = tmp_path / f"eyebench-jobs-{int(dead.stdout)}-abc"
    live = tmp_path / f"eyebench-jobs-{os.getpid()}-def"
    other = tmp_path / "eyebench-jobs-notapid"
    for folder in (stale, live, other):
        folder.mkdir()
    (stale / "sock").write_text("")
    assert jobserver._remove_stale_folders(str(tmp_path)) == [str(stale)]
    assert not stale.exists() and live.exists() and other.exists()
