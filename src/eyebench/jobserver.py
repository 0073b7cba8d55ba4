"""A warm process that forks the jobs of a local Snakemake run, so that no job pays the imports.

A job in a Python process of its own imports numpy, SciPy, OpenCV, pyarrow, pytransform3d and
the eyebench modules of its study before it computes anything: 0.5-1.2 s of CPU for a job that
then computes for 0.5-7 s, about a quarter of the default study's CPU time
(``docs/performance.md``). For a local run, the Snakefile's ``onstart`` handler calls
:func:`start`: one server process imports those modules once (and parses the package's sources
for the code hashes), and the ``run:`` block of every rule (:func:`eyebench.workflow.job`, in a
thread of Snakemake's process) asks it to run the job (:func:`submit`). The server forks a child
for each job, which takes the job's working directory, environment, ``sys.path`` and standard
streams (passed over the socket), runs the job's function and exits with its status; the caller
waits for that status. Each job is still one Snakemake job with its own files, log, retries and
resumption; only the imports are shared. ``onsuccess`` and ``onerror`` call :func:`stop`.

A job runs in a process of its own (``python -m eyebench.workflow job``; nothing is sent) when
any of these holds:

- no server runs for this workflow on this host (``EYEBENCH_JOBSERVER`` unset, or naming another
  host, as on a cluster node); the server is started for local execution only;
- ``EYEBENCH_JOBSERVER=off`` in the environment of ``snakemake``;
- the connection fails, or the server refuses the job because a file of the eyebench package
  changed since it started (it then stops, so that no job runs old code).

The server watches its parent, the ``snakemake`` process: when that ends, by any means, the server
ends too and terminates the jobs it still runs. A job's child is terminated when its caller dies
(the connection closes); a caller that is a process's main thread passes SIGINT, SIGTERM and
SIGHUP on to it (Ctrl-C reaches the children with the terminal's process group). The socket lives
in a private temporary folder (mode 0700), removed when the server stops; the next start removes
the folders that runs killed by SIGKILL left behind.
"""

from __future__ import annotations

import gc
import importlib
import os
import pickle
import selectors
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["ENV", "PRELOAD", "exit_with", "start", "stop", "submit"]

#: The environment variable that tells a job where the server listens: ``<host>:<socket>``, or
#: ``off`` (set by the user) for no server.
ENV = "EYEBENCH_JOBSERVER"
#: What the server imports before it forks (a module that fails to import is skipped: the job
#: that needs it imports it, and fails, in its own child as it would in its own process).
PRELOAD = (
    "numpy",
    "scipy.linalg",
    "scipy.optimize",
    "scipy.interpolate",
    "scipy.spatial.transform",
    "scipy.stats",
    "cv2",
    "pyarrow",
    "pyarrow.parquet",
    "pandas",
    "pytransform3d.rotations",
    "pytransform3d.transformations",
    "pytransform3d.batch_rotations",
    "mrcal",
    "snakemake.iocontainers",
    "eyebench.workflow",
    "eyebench.study.runner",
    "eyebench.study.aggregate",
)
#: Seconds :func:`start` waits for the server to be ready (its imports take 2-4 s).
START_TIMEOUT_S = 60.0
#: Seconds a server waits between checks of its parent.
POLL_S = 1.0
#: The threads of the numerical libraries, the variables Snakemake's ``shell`` (hence a
#: ``script:`` job) sets to a job's thread count: 1, as every rule of the workflow has 1 thread.
#: The server sets them before it imports numpy, because a child cannot change them; a job's
#: own process gets them from :func:`eyebench.workflow.job_environment`.
THREAD_VARS = (
    "OMP_NUM_THREADS",
    "GOTO_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)
_HEADER = struct.Struct("!Q")
_PACKAGE = Path(__file__).resolve().parent


# ---------------------------------------------------------------------------------------------
# the job's side


def _address() -> str | None:
    """The server's socket path for this host, or None."""
    value = os.environ.get(ENV, "")
    host, sep, path = value.partition(":")
    if not sep or host != socket.gethostname() or not path:
        return None
    return path


def _send(sock: socket.socket, obj: Any, fds: Sequence[int] = ()) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    msg = _HEADER.pack(len(data)) + data
    if fds:
        sent = socket.send_fds(sock, [msg[:65536]], list(fds))
        msg = msg[sent:]
    sock.sendall(msg)


def _recv_exact(sock: socket.socket, n: int, buf: bytes = b"") -> bytes:
    while len(buf) < n:
        chunk = sock.recv(min(1 << 20, n - len(buf)))
        if not chunk:
            raise ConnectionError("connection closed")
        buf += chunk
    return buf


def _recv(sock: socket.socket, want_fds: int = 0) -> tuple[Any, list[int]]:
    fds: list[int] = []
    if want_fds:
        first, fds, _flags, _addr = socket.recv_fds(sock, 65536, want_fds)
        if not first:
            raise ConnectionError("connection closed")
    else:
        first = b""
    head = _recv_exact(sock, _HEADER.size, first)
    (n,) = _HEADER.unpack(head[: _HEADER.size])
    body = _recv_exact(sock, n, head[_HEADER.size :])
    return pickle.loads(body), fds


def submit(smk: Any, env: dict[str, str] | None = None) -> int | None:
    """Run the job of ``smk`` in a child of the server; its exit status, or None for no server.

    None means that nothing was run (no server for this workflow on this host, the connection
    failed, or the server refused the job): the caller runs the job in its own process.

    Parameters
    ----------
    smk : snakemake.iocontainers.Snakemake
        The job's ``snakemake`` object.
    env : dict, optional
        The job's environment; default this process's.

    Returns
    -------
    int or None
        The child's exit status (0 for success; minus the signal number if a signal ended it).
    """
    path = _address()
    if path is None:
        return None
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(path)
        request = {
            "smk": pickle.dumps(smk, protocol=pickle.HIGHEST_PROTOCOL),
            "cwd": os.getcwd(),
            "env": dict(os.environ if env is None else env),
            "path": list(sys.path),
        }
        _send(sock, request, fds=(0, 1, 2))
        answer, _ = _recv(sock)
    except (OSError, ConnectionError, EOFError, pickle.PickleError) as err:
        sock.close()
        print(
            f"eyebench: no job server at {path} ({err!r}); the job runs in its own process",
            file=sys.stderr,
        )
        return None
    if answer[0] != "pid":  # ("refused", reason)
        sock.close()
        print(
            f"eyebench: the job server refused the job ({answer[1]}); it runs in its own process",
            file=sys.stderr,
        )
        return None
    pid = answer[1]

    def forward(signum, _frame):
        try:
            os.kill(pid, signum)
        except ProcessLookupError:
            pass

    # A caller in a main thread passes its signals on; a run block (a thread of Snakemake's
    # process) cannot: Ctrl-C reaches the child with its process group, and the Snakefile's
    # onerror stops the server, which ends its children.
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, forward)
    try:
        while True:
            try:
                answer, _ = _recv(sock)
                break
            except InterruptedError:
                continue
    except (OSError, ConnectionError, EOFError):
        print(
            f"eyebench: the job server ended while it ran this job (child {pid})", file=sys.stderr
        )
        return 1
    finally:
        sock.close()
    return int(answer[1])


def exit_with(code: int) -> None:
    """End this process as the child ended: exit status ``code``, or its signal if negative.

    Parameters
    ----------
    code : int
        What :func:`submit` returned (not None).
    """
    if code < 0:
        signal.signal(-code, signal.SIG_DFL)
        os.kill(os.getpid(), -code)
        time.sleep(1.0)  # the signal ends this process here, unless it is one that does not:
    raise SystemExit(code if code >= 0 else 128 - code)  # then the shell's 128 + n


# ---------------------------------------------------------------------------------------------
# the server's side


def _preload(names: Iterable[str], studies: bool) -> list[str]:
    """Import what can be imported (and the studies' modules); the names that failed."""
    failed = []
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # the job that needs it fails in its own child, with its traceback
            failed.append(name)
    if not studies:
        return failed
    try:  # every registered study's module (what its chunk or table job imports)
        from eyebench.study import registry

        for study in registry.STUDIES:
            importlib.import_module(study.module)
    except Exception:
        failed.append("eyebench.study.registry")
    return failed


def _warm_code_hashes(root: Path) -> bool:
    """Parse and digest every source of the package once, before the first fork.

    Every job's provenance records the hash of the code it runs (:func:`eyebench._code.
    code_sha256`), which parses and digests the sources of its modules: about 0.3 s of CPU, a
    third of a typical chunk's. Those per-file results are cached by path and modification time,
    so the children then find them and compute the same value; the hash of each registered
    study's code (what its chunks' provenance records) is then cached whole. False if it failed
    (each job then computes its own).
    """
    try:
        from eyebench._code import code_sha256, package_modules
        from eyebench.study import registry

        code_sha256(package_modules(root), root)
        for study in registry.STUDIES:
            code_sha256(study.code)
    except Exception:
        return False
    return True


def _threads() -> int:
    """Threads of this process (Linux: every thread, native ones too; elsewhere Python's)."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        import threading

        return threading.active_count()


#: In a child of the server, the server's pid (None in any other process).
SERVER_PID: int | None = None


def _child(request: dict, fds: list[int], job: Callable[[Any], None]) -> int:
    """Run one job in the forked child; its exit status."""
    global SERVER_PID
    SERVER_PID = os.getppid()
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    sys.stdin = open(0, closefd=False)  # noqa: SIM115  (the job's own streams, never closed here)
    sys.stdout = open(1, "w", closefd=False, buffering=1)  # noqa: SIM115
    sys.stderr = sys.__stderr__ = open(2, "w", closefd=False, buffering=1)  # noqa: SIM115
    try:
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        sys.path[:] = request["path"]
        smk = pickle.loads(request["smk"])
        job(smk)
        return 0
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    except BaseException:
        traceback.print_exc()
        return 1
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:
                pass


def serve(
    folder: str,
    parent: int,
    job: Callable[[Any], None],
    preload: Iterable[str] | None = None,
    root: Path = _PACKAGE,
    warm_code_hashes: bool | None = None,
) -> None:
    """The server's loop: listen in ``folder``, fork a child per job, until ``parent`` ends.

    Parameters
    ----------
    folder : str
        A private folder; the socket is ``folder/sock``, created once everything is imported.
    parent : int
        The pid of the ``snakemake`` process; the server ends when it is no longer its parent.
    job : callable
        What a child runs with the job's ``snakemake`` object (the workflow passes
        :func:`eyebench.workflow.run_here`).
    preload : iterable of str, optional
        Modules imported before the first fork; default :data:`PRELOAD` and the module of
        every registered study.
    root : path
        The folder whose sources must not change (:func:`eyebench._code.source_stamp`);
        default the package.
    warm_code_hashes : bool, optional
        Parse and digest the package's sources before the first fork, so that a child's code
        hash is cheap (:func:`_warm_code_hashes`); default when ``preload`` is the default.
    """
    t0 = time.perf_counter()
    if warm_code_hashes is None:
        warm_code_hashes = preload is None
    for name in THREAD_VARS:
        os.environ[name] = "1"
    # pyarrow's jemalloc starts a background thread when it loads; a process with a second
    # thread must not fork (a lock held by that thread would stay locked in the child)
    os.environ["JE_ARROW_MALLOC_CONF"] = "background_thread:false"
    failed = _preload(PRELOAD if preload is None else preload, studies=preload is None)
    if warm_code_hashes and not _warm_code_hashes(_PACKAGE):
        failed.append("the code hashes")
    threads = _threads()
    if threads > 1:
        print(
            f"eyebench: the job server has {threads} threads after its imports and cannot fork "
            "safely; every job runs in its own process",
            file=sys.stderr,
            flush=True,
        )
        os.rmdir(folder)
        return
    # the imported objects move to a generation the collector never scans: a child's
    # collections then do not touch (and copy) the pages it shares with the server
    gc.collect()
    gc.freeze()
    from eyebench._code import source_stamp

    stamp = source_stamp(root)
    path = os.path.join(folder, "sock")
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path + ".new")
    listener.listen(64)
    os.rename(path + ".new", path)  # a job sees the socket only once it is listening
    print(
        f"eyebench: job server {os.getpid()} ready in {time.perf_counter() - t0:.1f} s "
        f"(every local job forks from it; {ENV}=off runs each in its own process)"
        + (f"; not preloaded: {', '.join(failed)}" if failed else ""),
        file=sys.stderr,
        flush=True,
    )

    sel = selectors.DefaultSelector()
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    os.set_blocking(wake_r, False)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    stopping = []
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(True))
    sel.register(listener, selectors.EVENT_READ, "listen")
    sel.register(wake_r, selectors.EVENT_READ, "wake")
    children: dict[int, socket.socket] = {}
    stale = False

    def reap() -> None:
        while children:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            conn = children.pop(pid, None)
            if conn is None:
                continue
            try:
                sel.unregister(conn)
            except KeyError:  # its caller went away before (the child was ended then)
                pass
            try:
                _send(conn, ("exit", os.waitstatus_to_exitcode(status)))
            except OSError:
                pass
            conn.close()

    try:
        while not stopping and os.getppid() == parent and not (stale and not children):
            for key, _ in sel.select(timeout=POLL_S):
                if key.data == "wake":
                    try:
                        while os.read(wake_r, 512):
                            pass
                    except BlockingIOError:
                        pass
                    reap()
                elif key.data == "listen":
                    conn, _ = listener.accept()
                    conn.settimeout(30.0)
                    try:
                        request, fds = _recv(conn, want_fds=3)
                    except (OSError, ConnectionError, EOFError, pickle.PickleError):
                        conn.close()
                        continue
                    if stale or source_stamp(root) != stamp:
                        stale = True
                        for fd in fds:
                            os.close(fd)
                        try:
                            _send(conn, ("refused", "the eyebench sources changed"))
                        except OSError:
                            pass
                        conn.close()
                        continue
                    pid = os.fork()
                    if pid == 0:  # the child: nothing of the server's loop survives
                        code = 1
                        try:
                            signal.set_wakeup_fd(-1)
                            for sig in (signal.SIGCHLD, signal.SIGTERM):
                                signal.signal(sig, signal.SIG_DFL)
                            sel.close()
                            listener.close()
                            conn.close()
                            os.close(wake_r)
                            os.close(wake_w)
                            for other in children.values():
                                other.close()
                            code = _child(request, fds, job)
                        finally:
                            os._exit(code)
                    for fd in fds:
                        os.close(fd)
                    children[pid] = conn
                    sel.register(conn, selectors.EVENT_READ, pid)
                    try:
                        _send(conn, ("pid", pid))
                    except OSError:  # the caller went away already: end its child
                        os.kill(pid, signal.SIGTERM)
                    reap()  # a child that ended before it was registered
                else:  # a job's caller went away while its child runs: end the child
                    try:
                        os.kill(key.data, signal.SIGTERM)
                    except ProcessLookupError:
                        pass
                    sel.unregister(key.fileobj)
            reap()
    finally:
        for pid in children:
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        listener.close()
        for name in ("sock", "sock.new"):
            try:
                os.unlink(os.path.join(folder, name))
            except FileNotFoundError:
                pass
        try:
            os.rmdir(folder)
        except OSError:
            pass


_server: subprocess.Popen | None = None
#: The socket folder of a run: ``<tmp>/eyebench-jobs-<pid of snakemake>-<random>``.
_FOLDER_PREFIX = "eyebench-jobs-"
_SERVE = (
    "from eyebench.jobserver import serve; from eyebench.workflow import run_here; "
    "serve({folder!r}, {parent}, run_here)"
)


def _remove_stale_folders(tmp: str | None = None) -> list[str]:
    """Remove the socket folders of runs that ended without cleaning up (SIGKILL); their names."""
    tmp = tmp or tempfile.gettempdir()
    removed = []
    for entry in os.scandir(tmp):
        name = entry.name
        if not name.startswith(_FOLDER_PREFIX) or not entry.is_dir(follow_symlinks=False):
            continue
        pid_text = name[len(_FOLDER_PREFIX) :].partition("-")[0]
        if not pid_text.isdigit() or entry.stat(follow_symlinks=False).st_uid != os.getuid():
            continue
        try:
            os.kill(int(pid_text), 0)
            continue  # that run is still going
        except ProcessLookupError:
            pass
        except PermissionError:
            continue
        shutil.rmtree(entry.path, ignore_errors=True)
        removed.append(entry.path)
    return removed


def start(enabled: bool = True) -> str | None:
    """Start a server for the jobs of this process's run; its address (also set in ``ENV``).

    Called by the Snakefile's ``onstart`` handler in the ``snakemake`` process, for local
    execution only, before the first job; it returns once the server listens. Does nothing
    (returns None) when ``enabled`` is false or ``ENV`` is ``off``, and returns None with a
    message if the server does not start.

    Parameters
    ----------
    enabled : bool
        False to start nothing (the workflow passes whether the execution is local).

    Returns
    -------
    str or None
        ``<host>:<socket path>``.
    """
    global _server
    if not enabled or os.environ.get(ENV, "").lower() == "off":
        return None
    _remove_stale_folders()
    folder = tempfile.mkdtemp(prefix=f"{_FOLDER_PREFIX}{os.getpid()}-")
    env = dict(os.environ)
    env.pop(ENV, None)
    _server = subprocess.Popen(
        # not ``-m eyebench.jobserver``: that would run a second copy of the module, __main__
        [sys.executable, "-c", _SERVE.format(folder=folder, parent=os.getpid())],
        env=env,
        stdin=subprocess.DEVNULL,
    )
    sock = os.path.join(folder, "sock")
    deadline = time.monotonic() + START_TIMEOUT_S
    while not os.path.exists(sock):  # the imports take a few seconds; no job waits for them
        if _server.poll() is not None or time.monotonic() > deadline:
            print(
                "eyebench: the job server did not start; every job runs in its own process",
                file=sys.stderr,
            )
            stop()
            return None
        time.sleep(0.05)
    address = f"{socket.gethostname()}:{sock}"
    os.environ[ENV] = address
    return address


def stop() -> None:
    """Stop the server :func:`start` started (it ends its running jobs' children first)."""
    global _server
    os.environ.pop(ENV, None)
    if _server is None:
        return
    if _server.poll() is None:
        _server.terminate()
        try:
            _server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            _server.kill()
            _server.wait()
    _server = None
