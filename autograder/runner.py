"""Where a grading's pytest runs: a fresh interpreter, or a child of a preloaded one.

Each grading runs the suites under pytest in a process of the grader's own (trusted: it
imports the suites and the plugin; the submission runs in the workers that the plugin
starts, each in its own sandbox). A fresh interpreter spends most of a second importing
pytest, numpy, scipy, gymnasium and the suites' libraries before its first test.
:class:`Preloaded` starts servers (``python -m autograder.runner``) that import them once
and fork one child per grading; ``grade-class`` uses it, so that a class pays for those
imports once per job instead of once per student.

Both runners take the same arguments and return pytest's exit status and its output. A
server reads one JSON line per grading and answers one JSON line with the child's exit
status; the child's output goes to a file in the grading's own folder.
"""

from __future__ import annotations

import ctypes
import importlib
import json
import os
import queue
import signal
import subprocess
import sys
import threading
from pathlib import Path

# What every grading's pytest imports, and what most suites import.
PRELOAD = (
    "numpy",
    "scipy.linalg",
    "gymnasium",
    "pytest",
    "_pytest.python",
    "_pytest.runner",
    "_pytest.fixtures",
    "_pytest.terminal",
    "envs",
    "autograder.plugin",
    "autograder.submission",
    "autograder.feedback",
    "autograder.boundary",
    "autograder.rollout",
    "autograder.training",
    "autograder.suites.hidden_lib.tabular",
)
# What only some assignments' suites import (torch alone takes 2 s), imported by a server
# before its first grading of one of them.
PRELOAD_FOR = {
    "05_reinforce": ("torch", "autograder.suites.hidden_lib.lqr"),
    "06_ppo_sac": ("torch", "autograder.suites.hidden_lib.ppo_sac"),
    "07_adjoint_shooting": ("torch", "autograder.suites.hidden_lib.control"),
}
KILLED = 3  # the status reported for a pytest that died of a signal: pytest's "internal error"


def fresh(args: list[str], env: dict[str, str], cwd: str) -> tuple[int, str]:
    """Run ``python -m pytest ARGS`` in a new interpreter."""
    run = subprocess.run([sys.executable, "-m", "pytest", *args], capture_output=True,
                         text=True, env=env, cwd=cwd)
    return run.returncode, run.stdout + run.stderr


class Preloaded:
    """Runs each pytest in a child forked from a server that has imported :data:`PRELOAD`.

    A server runs one grading at a time; threads that call at once get a server each,
    started when first needed and kept until :meth:`close`. Use it as a context manager.
    """

    def __init__(self, modules: tuple[str, ...] = PRELOAD):
        self.modules = modules
        self._idle: queue.SimpleQueue[_Server] = queue.SimpleQueue()
        self._servers: list[_Server] = []
        self._lock = threading.Lock()

    def __call__(self, args: list[str], env: dict[str, str], cwd: str) -> tuple[int, str]:
        server = self._take()
        log = Path(cwd) / "pytest.log"
        assignment = args[args.index("--assignment") + 1] if "--assignment" in args else None
        try:
            status = server.run(list(args), dict(env), str(cwd), str(log),
                                PRELOAD_FOR.get(assignment, ()))
        finally:
            if server.alive():
                self._idle.put(server)
        output = log.read_text(encoding="utf-8", errors="replace") if log.exists() else ""
        if status is None:
            return KILLED, output + "\n[the grading server stopped]"
        if status < 0:
            return KILLED, output + f"\n[the grading's pytest was killed by signal {-status}]"
        return status, output

    def _take(self) -> _Server:
        """An idle server, or a new one."""
        while True:
            try:
                server = self._idle.get_nowait()
            except queue.Empty:
                break
            if server.alive():
                return server
        server = _Server(self.modules)
        with self._lock:
            self._servers.append(server)
        return server

    def close(self) -> None:
        with self._lock:
            servers, self._servers = self._servers, []
        for server in servers:
            server.close()

    def __enter__(self) -> Preloaded:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class _Server:
    def __init__(self, modules: tuple[str, ...]):
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(
            p for p in (str(Path(__file__).resolve().parent.parent),
                        os.environ.get("PYTHONPATH")) if p)}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "autograder.runner", *modules],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)

    def alive(self) -> bool:
        return self.process.poll() is None

    def run(self, args: list[str], env: dict[str, str], cwd: str, log: str,
            preload: tuple[str, ...] = ()) -> int | None:
        """The exit status of one grading's pytest (negative: a signal); None if the server
        is gone."""
        request = json.dumps({"args": args, "env": env, "cwd": cwd, "log": log,
                              "preload": list(preload)})
        try:
            self.process.stdin.write(request.encode() + b"\n")
            self.process.stdin.flush()
            line = self.process.stdout.readline()
        except (BrokenPipeError, OSError):
            line = b""
        if not line:
            self.close()
            return None
        return int(json.loads(line)["status"])

    def close(self) -> None:
        try:
            self.process.stdin.close()
        except OSError:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()


# ----------------------------------------------------------------------------------------
# The server side: python -m autograder.runner MODULE...


def serve(modules: list[str]) -> None:
    """Import ``modules``, then fork a pytest for each request line on stdin, until it
    closes (the grader is done, or gone)."""
    _import(modules)
    requests, replies = sys.stdin.buffer, sys.stdout.buffer
    while line := requests.readline():
        request = json.loads(line)
        _import(request.pop("preload", ()))
        pid = os.fork()
        if pid == 0:
            code = KILLED
            try:
                code = _run_pytest(**request)
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        replies.write(json.dumps({"status": os.waitstatus_to_exitcode(status)}).encode()
                      + b"\n")
        replies.flush()


def _import(modules) -> None:
    for module in modules:
        if module in sys.modules:
            continue
        try:
            importlib.import_module(module)
        except Exception:  # noqa: BLE001 - a module missing here is imported by the child
            pass


def _run_pytest(args: list[str], env: dict[str, str], cwd: str, log: str) -> int:
    """In the forked child: become the grading's ``python -m pytest``; return its status."""
    _die_with_parent(signal.SIGKILL)
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)
    null = os.open(os.devnull, os.O_RDONLY)
    output = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(null, 0)
    os.dup2(output, 1)
    os.dup2(output, 2)
    os.close(null)
    os.close(output)
    sys.stdin = open(0, encoding="utf-8", closefd=False)  # noqa: SIM115
    sys.stdout = open(1, "w", encoding="utf-8", errors="replace", closefd=False)  # noqa: SIM115
    sys.stderr = open(2, "w", encoding="utf-8", errors="replace", closefd=False)  # noqa: SIM115
    sys.argv = ["pytest", *args]
    try:
        import pytest

        code = int(pytest.main(args))
    except SystemExit as exit_:
        code = exit_.code if isinstance(exit_.code, int) else 1
    except BaseException:  # noqa: BLE001 - reported in the log, as pytest's internal error
        import traceback

        traceback.print_exc()
        code = KILLED
    sys.stdout.flush()
    sys.stderr.flush()
    return code


def _die_with_parent(sig: int) -> None:
    """Linux: get ``sig`` when the parent ends (the server, which has a single thread)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(sig))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


if __name__ == "__main__":
    serve(sys.argv[1:])
