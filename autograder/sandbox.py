"""Limits and isolation for untrusted processes. It knows nothing about notebooks.

A sandboxed process is started

- under bubblewrap where it is installed: a root of its own holding only the system's
  libraries and the paths the caller exposes (read-only), a private ``/tmp`` (a scratch
  folder of its own), the paths the caller hides behind empty folders, no network, and its
  own process namespace (when it ends, everything it started ends too);
- with rlimits set before it runs: address space, file size, core dumps, open files;
- in a session of its own, so that its whole process group can be killed.

From outside, a watchdog thread sums the resident memory of the process tree and kills it
over the cap, and a reader thread keeps the head of its output and kills it when the output
floods. :meth:`Sandboxed.kill` sends SIGKILL to every process of the tree, which no signal
handler can ignore. The grading process also becomes a child subreaper, so processes that a
submission double-forks to escape are re-parented to it and are found and killed too.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import psutil

try:
    import resource
except ImportError:  # Windows: no rlimits, and no sandbox; check() still imports this module
    resource = None

PR_SET_CHILD_SUBREAPER = 36


@dataclass(frozen=True)
class Limits:
    """What a sandboxed process may use."""

    memory_bytes: int = 4 * 2**30
    output_bytes: int = 64 * 1024
    flood_bytes: int = 32 * 2**20
    file_bytes: int = 256 * 2**20
    open_files: int = 1024
    processes: int = 64
    cpu_seconds: int = 1800


@dataclass(frozen=True)
class Isolation:
    """How a sandboxed process is kept apart from the grader."""

    mode: str = "auto"  # "auto": bubblewrap where installed; "bwrap"; "none"
    hide: tuple[str, ...] = field(default_factory=tuple)
    #: what the process may read besides the system: its interpreter and its code
    expose: tuple[str, ...] = field(default_factory=tuple)

    def resolved(self) -> str:
        """``bwrap``, else (as root) ``user``: an unprivileged uid, else ``none``."""
        if self.mode == "auto":
            if bubblewrap_works():
                return "bwrap"
            return "user" if unprivileged_user_works() else "none"
        return self.mode


_probed: dict[str, bool] = {}  # what this machine was found to allow, once per process
NOBODY = 65534


def unprivileged_user_works() -> bool:
    """Whether, as root, this Python can run as the unprivileged user ``nobody``."""
    if "user" not in _probed:
        ok = False
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            try:
                probe = subprocess.run(
                    [sys.executable, "-c", "import autograder.worker, numpy"],
                    capture_output=True, timeout=60, preexec_fn=_drop_privileges,
                    cwd="/", env={**os.environ, "HOME": "/tmp"},
                )
                ok = probe.returncode == 0
            except (OSError, subprocess.TimeoutExpired):
                ok = False
        _probed["user"] = ok
    return _probed["user"]


def _drop_privileges() -> None:
    os.setgroups([])
    os.setgid(NOBODY)
    os.setuid(NOBODY)


def lock_away(paths: tuple[str, ...]) -> None:
    """Make ``paths`` unreadable to anyone but their owner (root): for the ``user`` mode."""
    for path in paths:
        target = Path(path)
        if target.exists():
            os.chmod(target, 0o700 if target.is_dir() else 0o600)


def bubblewrap_works() -> bool:
    """Whether bubblewrap is installed and can make a sandbox on this machine."""
    if "bwrap" not in _probed:
        path = shutil.which("bwrap")
        ok = False
        if path:
            try:
                probe = subprocess.run(
                    [path, *_bwrap_args("/tmp"), "true"],
                    capture_output=True, timeout=20,
                )
                ok = probe.returncode == 0
            except (OSError, subprocess.TimeoutExpired):
                ok = False
        _probed["bwrap"] = ok
    return _probed["bwrap"]


# What every sandboxed Python needs from the system, read-only. Nothing else of the host's
# file system is there: not the home folders, not other submissions, not the grader's files.
SYSTEM_DIRS = ("/usr",)
SYSTEM_LINKS = ("/bin", "/lib", "/lib64", "/sbin")
SYSTEM_FILES = ("/etc/ld.so.cache", "/etc/ld.so.conf", "/etc/ld.so.conf.d", "/etc/localtime",
                "/etc/passwd", "/etc/group", "/etc/nsswitch.conf", "/etc/alternatives",
                "/etc/fonts", "/etc/mime.types", "/etc/os-release")


def _bwrap_args(scratch: str, expose: tuple[str, ...] = (), hide: tuple[str, ...] = ()
                ) -> list[str]:
    """bubblewrap's arguments: a root of its own with only the system and ``expose`` in it."""
    args = []
    for path in SYSTEM_DIRS:
        args += ["--ro-bind", path, path]
    for path in SYSTEM_LINKS:
        if os.path.islink(path):
            args += ["--symlink", os.readlink(path), path]
        elif os.path.isdir(path):
            args += ["--ro-bind", path, path]
    for path in SYSTEM_FILES:
        args += ["--ro-bind-try", path, path]
    args += [
        "--dev", "/dev",
        "--proc", "/proc",
        "--bind", scratch, "/tmp",
        "--tmpfs", "/dev/shm",
    ]
    for path in _existing(expose):
        args += ["--ro-bind", path, path]
    for path in hide:
        resolved = Path(path).resolve()
        if resolved.is_dir():
            args += ["--tmpfs", str(resolved)]
        elif resolved.exists():
            args += ["--ro-bind", "/dev/null", str(resolved)]
    return args + [
        "--remount-ro", "/",  # the new root itself takes no writes: only /tmp and /dev/shm do
        "--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts",
        "--die-with-parent", "--new-session",
        "--chdir", "/tmp",
    ]


def _existing(paths: tuple[str, ...]) -> list[str]:
    """The existing paths among ``paths``, resolved, outermost first, without repeats."""
    found: list[Path] = []
    for resolved in sorted({Path(p).resolve() for p in paths if p}, key=lambda p: len(p.parts)):
        if resolved.exists() and not any(resolved.is_relative_to(p) for p in found):
            found.append(resolved)
    return [str(p) for p in found]


def become_subreaper() -> None:
    """Adopt orphaned descendants, so an escaped daemon can still be found and killed."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


class Output:
    """Reads a process's output: keeps the first ``keep`` bytes, counts all of them."""

    def __init__(self, stream, keep: int, flood: int, on_flood):
        self.head = bytearray()
        self.total = 0
        self._keep, self._flood, self._on_flood = keep, flood, on_flood
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream) -> None:
        while chunk := stream.read1(65536) if hasattr(stream, "read1") else stream.read(65536):
            self.total += len(chunk)
            room = self._keep - len(self.head)
            if room > 0:
                self.head.extend(chunk[:room])
            if self.total > self._flood:
                self._on_flood()
        stream.close()

    def text(self) -> str:
        text = self.head.decode("utf-8", errors="replace")
        if self.total > len(self.head):
            text += f"\n[… {self.total - len(self.head)} more bytes of output not kept]"
        return text

    def join(self, timeout: float = 2.0) -> None:
        self._thread.join(timeout)


class Sandboxed:
    """A running sandboxed process: ``pid``, its pipes, and how it was stopped, if it was."""

    def __init__(self, command: list[str], *, limits: Limits, isolation: Isolation,
                 pass_fds: tuple[int, ...] = (), env: dict[str, str] | None = None,
                 private: dict[str, str] | None = None,
                 seed: dict[str, Path] | None = None):
        """``private``: environment variables naming places in the process's own ``/tmp``
        (relative paths, such as ``{"HOME": ""}``); ``seed``: files copied there before it
        starts (relative path → source), such as caches it would otherwise rebuild."""
        self.limits = limits
        self.stopped_for: str | None = None
        self.scratch = tempfile.mkdtemp(prefix="autograder-scratch-")
        os.chmod(self.scratch, 0o777)
        self.isolation = isolation.resolved()
        # Under bubblewrap the scratch folder is the process's /tmp; otherwise it is its cwd.
        tmp = "/tmp" if self.isolation == "bwrap" else self.scratch
        env = {**(env or os.environ),
               **{name: os.path.join(tmp, place) if place else tmp
                  for name, place in (private or {}).items()}}
        _seed(Path(self.scratch), seed or {})
        if self.isolation == "bwrap":
            sandbox = _bwrap_args(self.scratch, isolation.expose, isolation.hide)
            command = [shutil.which("bwrap"), *sandbox, *command]
            cwd = None
        else:
            cwd = self.scratch
            if self.isolation == "user":
                lock_away(isolation.hide)
        become_subreaper()
        self.process = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            pass_fds=pass_fds,
            env=env,
            cwd=cwd,
            start_new_session=True,
            preexec_fn=self._apply_rlimits,
        )
        self.pid = self.process.pid
        self.started = time.monotonic()
        self.output = Output(self.process.stdout, limits.output_bytes, limits.flood_bytes,
                             lambda: self.kill("output"))
        self._watching = True
        self._watchdog = threading.Thread(target=self._watch_memory, daemon=True)
        self._watchdog.start()

    def _apply_rlimits(self) -> None:
        limits = self.limits
        rlimits = [
            (resource.RLIMIT_AS, limits.memory_bytes * 2),
            (resource.RLIMIT_FSIZE, limits.file_bytes),
            (resource.RLIMIT_CORE, 0),
            (resource.RLIMIT_NOFILE, limits.open_files),
            (resource.RLIMIT_CPU, limits.cpu_seconds),
        ]
        if self.isolation == "user":  # counted per user: meaningful once we are not root
            rlimits.append((resource.RLIMIT_NPROC, limits.processes))
        for which, value in rlimits:
            try:
                resource.setrlimit(which, (value, value))
            except (ValueError, OSError):
                pass
        if self.isolation == "user":
            _drop_privileges()

    def _tree(self) -> list[psutil.Process]:
        try:
            root = psutil.Process(self.pid)
            if not _PROC_CHILDREN:
                return [root, *root.children(recursive=True)]
        except psutil.Error:
            return []
        tree = [root]
        for pid in _descendants(self.pid):
            try:
                tree.append(psutil.Process(pid))
            except psutil.Error:
                pass
        return tree

    def _watch_memory(self) -> None:
        while self._watching and self.process.poll() is None:
            resident = 0
            tree = self._tree()
            if len(tree) > self.limits.processes + 2:  # bubblewrap and its init come extra
                self.kill("processes")
                return
            for process in tree:
                try:
                    resident += process.memory_info().rss
                except psutil.Error:
                    pass
            if resident > self.limits.memory_bytes:
                self.kill("memory")
                return
            time.sleep(0.1)

    def alive(self) -> bool:
        return self.process.poll() is None

    def kill(self, reason: str | None = None) -> None:
        """SIGKILL the process, its group and every descendant; then reap it."""
        if reason and self.stopped_for is None and self.alive():
            self.stopped_for = reason
        seen: set[int] = set()
        for _ in range(5):
            tree = self._tree()
            seen.update(p.pid for p in tree if p.pid != self.pid)
            for process in tree:
                try:
                    process.send_signal(signal.SIGKILL)
                except psutil.Error:
                    pass
            try:
                os.killpg(self.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            if not tree:
                break
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL cannot be ignored
            pass
        _reap(seen)

    def close(self) -> None:
        self._watching = False
        self.kill()
        self.output.join()
        shutil.rmtree(self.scratch, ignore_errors=True)


def _seed(scratch: Path, files: dict[str, Path]) -> None:
    """Copy ``files`` into ``scratch``, each writable by whoever the process runs as."""
    for relative, source in files.items():
        target = scratch / relative
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            os.chmod(target.parent, 0o777)
            shutil.copyfile(source, target)
            os.chmod(target, 0o666)
        except OSError:  # a cache that cannot be copied is rebuilt by the process
            pass


def _descendants(pid: int) -> list[int]:
    """The descendants of ``pid``, from ``/proc/PID/task/TID/children``: a walk of the tree
    alone, where psutil reads every process of the system (the watchdog does this 10 times a
    second)."""
    found, queue = [], [pid]
    while queue:
        parent = queue.pop()
        try:
            threads = os.listdir(f"/proc/{parent}/task")
        except OSError:
            continue
        for thread in threads:
            try:
                with open(f"/proc/{parent}/task/{thread}/children") as children:
                    pids = [int(child) for child in children.read().split()]
            except (OSError, ValueError):
                continue
            found.extend(pids)
            queue.extend(pids)
    return found


_PROC_CHILDREN = os.path.exists(f"/proc/{os.getpid()}/task/{os.getpid()}/children")


def _reap(pids: set[int], patience: float = 1.0) -> None:
    """Wait for those of ``pids`` that were re-parented to this process (as its subreaper)."""
    deadline = time.monotonic() + patience
    left = set(pids)
    while left and time.monotonic() < deadline:
        for pid in list(left):
            try:
                done, _ = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:  # not ours, or already reaped
                left.discard(pid)
                continue
            if done:
                left.discard(pid)
        if left:
            time.sleep(0.02)


def kill_orphans() -> int:
    """Kill every descendant of this process: what submissions left behind. Returns a count."""
    killed = 0
    for _ in range(5):
        try:
            children = psutil.Process().children(recursive=True)
        except psutil.Error:
            return killed
        if not children:
            break
        for child in children:
            try:
                child.send_signal(signal.SIGKILL)
                killed += 1
            except psutil.Error:
                pass
        psutil.wait_procs(children, timeout=2)
    return killed
