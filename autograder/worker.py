"""The worker: the only code that runs a submission's code.

It is started by the sandbox as ``python -m autograder.worker REQUESTS_FD RESPONSES_FD`` and
speaks the boundary's framed JSON over those two pipes; the submission's own output goes to
stdout and stderr, which the grader reads and caps. The worker

1. runs the notebook's code cells in order through IPython's own shell (no kernel), so that
   ``display``, ``get_ipython()`` and ``%matplotlib`` behave as in Jupyter, refusing shell
   escapes and going on after a cell that raises;
2. then answers calls: ``call`` a function of the notebook, ``call_handle`` a value it kept.

It never sees a suite or a solution: cells arrive over the pipe.
"""

from __future__ import annotations

import os
import sys
import traceback
from typing import Any

from autograder import boundary

MAX_TRACEBACK = 4000


class Worker:
    def __init__(self, requests_fd: int, responses_fd: int):
        self._requests = open(requests_fd, "rb", buffering=0, closefd=True)
        self._responses = open(responses_fd, "wb", buffering=0, closefd=True)
        self._handles: dict[int, Any] = {}
        self._refused: list[str] = []
        self.shell = None
        self._cell_index = 0

    # -- protocol --------------------------------------------------------------------------

    def send(self, message: dict) -> None:
        self._responses.write(boundary.dumps(message))

    def reply(self, message: dict) -> None:
        """Send a call's reply; a value that cannot be framed becomes an error reply."""
        try:
            frame = boundary.dumps(message)
        except (TypeError, ValueError, boundary.BoundaryError) as error:
            frame = boundary.dumps({"ok": False, "error": {
                "type": "BoundaryError", "message": f"the value cannot cross: {error}"}})
        self._responses.write(frame)

    def receive(self) -> dict | None:
        header = self._read_exactly(4)
        if header is None:
            return None
        body = self._read_exactly(boundary.parse_header(header))
        return None if body is None else boundary.loads(body)

    def _read_exactly(self, count: int) -> bytes | None:
        chunks, left = [], count
        while left:
            chunk = self._requests.read(left)
            if not chunk:
                return None
            chunks.append(chunk)
            left -= len(chunk)
        return b"".join(chunks)

    def serve(self) -> None:
        while (request := self.receive()) is not None:
            op = request.get("op")
            if op == "run":
                self.run_cells(request["cells"])
            elif op in ("call", "call_handle"):
                self.reply(self.call(request, handle=op == "call_handle"))
            elif op == "map_handle":
                self.reply(self.map_handle(request))
            elif op == "bye":
                return
            else:
                self.send({"ok": False, "error": {"type": "ProtocolError",
                                                  "message": f"unknown op {op!r}"}})

    # -- cells -----------------------------------------------------------------------------

    def start_shell(self) -> None:
        from IPython.core.interactiveshell import InteractiveShell

        shell = InteractiveShell.instance(colors="nocolor")
        shell.compile.get_code_name = lambda raw, code, number: f"<cell {self._cell_index}>"
        shell.enable_gui = lambda gui=None: None  # as ipykernel does: no event loop here
        shell.system = shell.system_raw = shell.system_piped = self._refuse_system
        shell.getoutput = self._refuse_getoutput
        from autograder.notebook import SHELL_CELL_MAGICS, SHELL_LINE_MAGICS

        magics = shell.magics_manager.magics
        for name in SHELL_CELL_MAGICS:
            if name in magics["cell"]:
                magics["cell"][name] = self._refusing_magic("%%" + name)
        for name in SHELL_LINE_MAGICS:
            if name in magics["line"]:
                magics["line"][name] = self._refusing_magic("%" + name)
        self.shell = shell

    def _refuse(self, what: str) -> None:
        self._refused.append(what)
        print(f"[autograder] refused while grading: {what}", file=sys.stderr)

    def _refuse_system(self, command, *args, **kwargs):
        self._refuse(f"!{command}")
        return 0

    def _refuse_getoutput(self, command, *args, **kwargs):
        self._refuse(f"!{command}")
        return ""

    def _refusing_magic(self, name: str):
        def refused(*args, **kwargs):
            self._refuse(name)

        return refused

    def run_cells(self, cells: list[dict]) -> None:
        if self.shell is None:
            self.start_shell()
        seed_everything()
        for cell in cells:
            self._cell_index = cell["index"]
            self._refused = []
            self.send({"event": "cell_start", "index": cell["index"]})
            self.shell.execution_count = cell["index"]
            result = self.shell.run_cell(cell["source"], store_history=True)
            sys.stdout.flush()
            sys.stderr.flush()
            error = result.error_before_exec or result.error_in_exec
            report = {"event": "cell_done", "index": cell["index"], "refused": self._refused}
            if error is not None and not isinstance(error, KeyboardInterrupt):
                report["error"] = describe(error)
            self.send(report)
        self.send({"event": "ran"})

    # -- calls -----------------------------------------------------------------------------

    def call(self, request: dict, handle: bool = False) -> dict:
        try:
            if handle:
                target = self._handles[request["id"]]
            else:
                name = request["name"]
                namespace = self.shell.user_ns if self.shell is not None else {}
                if name not in namespace:
                    return {"ok": False, "error": {"type": "MissingFunction", "message": name}}
                target = namespace[name]
                if not callable(target):
                    return {"ok": False, "error": {
                        "type": "NotCallable", "message": f"{name} is a {type(target).__name__}"}}
            tensors: dict[str, Any] = {}
            args = boundary.decode_from_grader(request.get("args", []), build=self._build)
            kwargs = self._decode_kwargs(request.get("kwargs", {}), tensors)
        except Exception as error:  # noqa: BLE001 - reported to the grader as data
            return {"ok": False, "error": {"type": "ProtocolError", "message": repr(error)}}
        try:
            seed_everything()
            value = target(*args, **kwargs)
            grad = request.get("grad")
            if grad is not None:
                value = with_gradients(value, grad, tensors)
        except BaseException as error:  # noqa: BLE001 - the submission's error, as data
            if isinstance(error, SystemExit | KeyboardInterrupt):
                error = RuntimeError(f"the function raised {type(error).__name__}")
            return {"ok": False, "error": describe(error)}
        if request.get("keep"):
            return {"ok": True, "value": self._keep(value)}
        try:
            return {"ok": True, "value": boundary.encode(value, keep=self._keep)}
        except Exception as error:  # noqa: BLE001
            return {"ok": False, "error": {"type": "BoundaryError", "message": str(error)}}

    def map_handle(self, request: dict) -> dict:
        """Call a kept value once per argument list of a batch: ``act`` on many observations
        in one exchange. The first error stops the batch and is reported."""
        try:
            target = self._handles[request["id"]]
            batch = boundary.decode_from_grader(request.get("batch", []), build=self._build)
            if not isinstance(batch, list) or not all(isinstance(a, list) for a in batch):
                raise boundary.BoundaryError("a batch is a list of argument lists")
        except Exception as error:  # noqa: BLE001 - reported to the grader as data
            return {"ok": False, "error": {"type": "ProtocolError", "message": repr(error)}}
        try:
            seed_everything()
            values = [target(*args) for args in batch]
        except BaseException as error:  # noqa: BLE001 - the submission's error, as data
            if isinstance(error, SystemExit | KeyboardInterrupt):
                error = RuntimeError(f"the function raised {type(error).__name__}")
            return {"ok": False, "error": describe(error)}
        try:
            return {"ok": True, "value": boundary.encode(values)}
        except Exception as error:  # noqa: BLE001
            return {"ok": False, "error": {"type": "BoundaryError", "message": str(error)}}

    def _decode_kwargs(self, node: Any, tensors: dict) -> dict:
        return decode_kwargs(node, self._build, tensors)

    def _keep(self, value: Any) -> dict:
        handle_id = len(self._handles) + 1
        self._handles[handle_id] = value
        return {"$": "handle", "id": handle_id, "type": type(value).__name__}

    def _build(self, tag: str, node: dict) -> Any:
        return build_spec(tag, node, self._handles)


def build_spec(tag: str, node: dict, handles: dict[int, Any]) -> Any:
    """Build the live object a grader's spec describes (see ``autograder.boundary``)."""

    def build(inner_tag: str, inner: dict) -> Any:
        return build_spec(inner_tag, inner, handles)

    if tag == "rng":
        import numpy as np

        return np.random.default_rng(node["seed"])
    if tag == "env":
        import gymnasium as gym

        import envs  # noqa: F401 - registers the course environments

        kwargs = boundary.decode_from_grader(node["kwargs"], build=build)
        env = gym.make(node["id"], **kwargs)
        env.reset(seed=node["seed"])
        env.action_space.seed(node["seed"])
        env.observation_space.seed(node["seed"])
        return env
    if tag == "mdp":
        import envs

        return envs.TabularMDP(
            P=boundary.decode_array(node["P"]),
            R=boundary.decode_array(node["R"]),
            terminal=boundary.decode_array(node["terminal"]),
        )
    if tag == "tensor":
        import torch

        array = boundary.decode_array(node["array"])
        return torch.tensor(array, dtype=torch.float64, requires_grad=node["requires_grad"])
    if tag == "control":
        import envs.control

        system = envs.control.SYSTEMS.get(node["name"])
        if system is None:
            raise boundary.BoundaryError(f"envs.control has no system {node['name']!r}; it has "
                                         f"{', '.join(envs.control.SYSTEMS)}")
        kwargs = boundary.decode_from_grader(node["kwargs"], build=build)
        return system(**kwargs)
    if tag == "handle":
        return handles[node["id"]]
    raise boundary.BoundaryError(f"unknown spec {tag!r}")


GLOBAL_SEED = 0


def seed_everything() -> None:
    """Reset the global random generators, so that a call's result never depends on what ran
    before it (nor on the order of the tests): Python's ``random``, numpy's and torch's."""
    import random

    import numpy as np

    random.seed(GLOBAL_SEED)
    np.random.seed(GLOBAL_SEED)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.manual_seed(GLOBAL_SEED)
        torch.set_num_threads(1)


def decode_kwargs(node: Any, build, tensors: dict) -> dict:
    """Keyword arguments from the grader; the tensors among them are noted by name."""
    kwargs = boundary.decode_from_grader(node, build=build)
    if not isinstance(kwargs, dict):
        raise boundary.BoundaryError("keyword arguments must be a dict")
    for key, value in kwargs.items():
        if _is_tensor(value):
            tensors[key] = value
    return kwargs


def with_gradients(value: Any, names: list[str], tensors: dict) -> tuple:
    """``(value, {name: gradient})`` of a torch scalar w.r.t. the named input tensors."""
    import torch

    if not isinstance(value, torch.Tensor):
        raise TypeError(f"expected a torch scalar, got a {type(value).__name__}")
    if value.numel() != 1:
        raise TypeError(f"expected a torch scalar, got a tensor of shape {tuple(value.shape)}")
    missing = [n for n in names if n not in tensors]
    if missing:
        raise TypeError(f"no tensor argument named {missing[0]}")
    if value.requires_grad:
        wanted = [tensors[n] for n in names]
        grads = torch.autograd.grad(value.reshape(()), wanted, allow_unused=True)
    else:
        grads = [None] * len(names)
    arrays = [None if g is None else g.detach().cpu().numpy() for g in grads]
    return float(value.detach().reshape(())), dict(zip(names, arrays, strict=True))


def _is_tensor(value: Any) -> bool:
    return type(value).__module__.startswith("torch") and hasattr(value, "requires_grad")


def describe(error: BaseException) -> dict:
    """An exception as data: its type, message, and the frames from the notebook's cells."""
    frames = traceback.extract_tb(error.__traceback__)
    lines = []
    for frame in frames:
        if frame.filename.startswith("<cell "):
            where = frame.filename.strip("<>")
            lines.append(f"  {where}, line {frame.lineno}, in {frame.name}")
            if frame.line:
                lines.append(f"    {frame.line.strip()}")
    if frames and not frames[-1].filename.startswith("<cell "):
        last = frames[-1]
        lines.append(f"  {os.path.basename(last.filename)}, line {last.lineno}, in {last.name}")
    try:
        message = str(error)
    except Exception:  # noqa: BLE001
        message = "<unprintable message>"
    return {
        "type": type(error).__name__,
        "message": message[:MAX_TRACEBACK],
        "traceback": "\n".join(lines)[-MAX_TRACEBACK:],
    }


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    requests_fd, responses_fd = int(argv[0]), int(argv[1])
    os.environ["AUTOGRADER_GRADING"] = "1"
    worker = Worker(requests_fd, responses_fd)
    worker.serve()
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
