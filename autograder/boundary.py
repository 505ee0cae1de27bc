"""The one codec both sides of the grading boundary use.

Everything that crosses between the trusted grader and the untrusted worker is a JSON
document built from these tagged values:

==========================  ==========================================================
value                       encoding
==========================  ==========================================================
None, bool, int, float, str  JSON's own (NaN and ±inf as JSON's ``NaN`` / ``Infinity``)
list                        a JSON array
tuple, set                  ``{"$": "tuple" | "set", "v": [...]}``
dict                        ``{"$": "dict", "items": [[k, v], ...]}`` (keys of any data type)
numeric ``numpy.ndarray``   ``{"$": "array", "dtype": "<f8", "shape": [...], "data": base64}``
a value kept in the worker  ``{"$": "handle", "id": 3, "type": "function"}``
==========================  ==========================================================

The grader also sends *specs*, which the worker turns into live objects: an environment
(``Env``), a random generator (``Rng``), a ``TabularMDP``, a torch tensor (``Tensor``) and an
``envs.control`` system (``Control``). The worker never sends specs back.

``decode_from_worker`` is the only function the grader applies to what a worker says. It
builds nothing but the plain values of the table and :class:`Handle` references, validates
every field, and raises :class:`BoundaryError` on anything else. Nothing from the worker is
unpickled, evaluated or imported. A new kind of value is added here and nowhere else.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np

MAX_MESSAGE_BYTES = 256 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 1_000_000
MAX_STRING = 1_000_000
_ARRAY_KINDS = "biufc"


class BoundaryError(ValueError):
    """A value that may not cross the boundary, or a malformed message."""


# ----------------------------------------------------------------------------------------
# Specs: descriptions of live objects that the worker builds on its side.


@dataclass(frozen=True)
class Env:
    """A gymnasium environment, built in the worker by ``gym.make(id, **kwargs)``.

    The worker calls ``env.reset(seed=seed)`` and ``env.action_space.seed(seed)`` before
    handing it to the student's function.
    """

    id: str
    seed: int = 0
    kwargs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Rng:
    """A ``numpy.random.Generator``, rebuilt in the worker as ``default_rng(seed)``."""

    seed: int


@dataclass(frozen=True)
class Tensor:
    """A float64 torch tensor built in the worker from ``array``."""

    array: Any
    requires_grad: bool = False


@dataclass(frozen=True)
class Control:
    """An ``envs.control`` system, built in the worker as ``envs.control.<name>(**kwargs)``.

    ``name`` is one of ``envs.control.SYSTEMS`` (``"EarthMoon"``, ``"LinearQuadratic"``); the
    matrices among ``kwargs`` cross as arrays: ``Control("EarthMoon", {"x_target": x0})``.
    """

    name: str
    kwargs: dict = field(default_factory=dict)


class Handle:
    """A value that stayed in the worker, such as a trained policy ``act``.

    Calling it runs the call in the worker; the grader never holds the object itself.
    """

    def __init__(self, owner: Any, handle_id: int, type_name: str, generation: int):
        self._owner = owner
        self.id = handle_id
        self.type_name = type_name
        self.generation = generation

    def __call__(self, *args, **kwargs):
        if self._owner is None:
            raise BoundaryError(f"this {self.type_name} handle is not attached to a worker")
        return self._owner.call_handle(self, args, kwargs)

    def map(self, batch: list[tuple], timeout: float | None = None) -> list:
        """``[self(*args) for args in batch]`` in one exchange with the worker."""
        if self._owner is None:
            raise BoundaryError(f"this {self.type_name} handle is not attached to a worker")
        return self._owner.map_handle(self, batch, timeout)

    def __repr__(self) -> str:
        return f"<{self.type_name} kept in the worker>"


# ----------------------------------------------------------------------------------------
# Encoding (used on both sides).


def encode_array(array: np.ndarray) -> dict:
    array = np.asarray(array)  # tobytes() below is C-ordered whatever the strides
    if array.dtype.kind in "fc" and array.dtype.itemsize > {"f": 8, "c": 16}[array.dtype.kind]:
        array = array.astype(np.float64 if array.dtype.kind == "f" else np.complex128)
    if array.dtype.kind not in _ARRAY_KINDS:
        raise BoundaryError(f"arrays of dtype {array.dtype} cannot cross; only numeric arrays can")
    return {
        "$": "array",
        "dtype": array.dtype.str,
        "shape": list(array.shape),
        "data": base64.b64encode(array.tobytes()).decode("ascii"),
    }


def encode(value: Any, *, keep=None, _depth: int = 0) -> Any:
    """Encode ``value`` as JSON-ready data.

    ``keep`` is called on any value that is not data; it returns the encoding that stands for
    it (the worker keeps the value and returns a handle). Without ``keep``, such a value is a
    :class:`BoundaryError`.
    """
    if _depth > MAX_DEPTH:
        raise BoundaryError(f"value is nested deeper than {MAX_DEPTH} levels")
    if value is None or type(value) in (bool, int, float, str):
        return value
    if isinstance(value, np.generic) and value.dtype.kind in _ARRAY_KINDS:
        kind = value.dtype.kind
        if kind == "c":
            return encode_array(np.asarray(value))
        return {"b": bool, "i": int, "u": int, "f": float}[kind](value)
    # Subclasses of the plain types cross as the plain type.
    for plain in (bool, int, float, str):
        if isinstance(value, plain):
            return plain(value)
    if isinstance(value, complex):
        return encode_array(np.asarray(value))
    if isinstance(value, np.ndarray):
        if value.dtype.kind in _ARRAY_KINDS:
            return encode_array(np.asarray(value))
        return _keep(value, keep)
    if _is_torch_tensor(value):
        return encode_array(value.detach().cpu().numpy())
    if isinstance(value, Handle):
        return {"$": "handle", "id": value.id, "type": value.type_name}
    if isinstance(value, Env | Rng | Tensor | Control):
        return _encode_spec(value, keep, _depth)
    if _is_tabular_mdp(value):
        return {
            "$": "mdp",
            "P": encode_array(np.asarray(value.P)),
            "R": encode_array(np.asarray(value.R)),
            "terminal": encode_array(np.asarray(value.terminal)),
        }
    if isinstance(value, list):
        return [encode(v, keep=keep, _depth=_depth + 1) for v in value]
    if isinstance(value, tuple):
        return {"$": "tuple", "v": [encode(v, keep=keep, _depth=_depth + 1) for v in value]}
    if isinstance(value, set | frozenset):
        return {"$": "set", "v": [encode(v, keep=keep, _depth=_depth + 1) for v in value]}
    if isinstance(value, dict):
        return {
            "$": "dict",
            "items": [
                [encode(k, keep=keep, _depth=_depth + 1), encode(v, keep=keep, _depth=_depth + 1)]
                for k, v in value.items()
            ],
        }
    return _keep(value, keep)


def _encode_spec(spec: Any, keep, depth: int) -> dict:
    if isinstance(spec, Env):
        return {"$": "env", "id": spec.id, "seed": int(spec.seed),
                "kwargs": encode(dict(spec.kwargs), _depth=depth + 1)}
    if isinstance(spec, Rng):
        return {"$": "rng", "seed": int(spec.seed)}
    if isinstance(spec, Tensor):
        return {"$": "tensor", "array": encode_array(np.asarray(spec.array, dtype=np.float64)),
                "requires_grad": bool(spec.requires_grad)}
    return {"$": "control", "name": spec.name,
            "kwargs": encode(dict(spec.kwargs), _depth=depth + 1)}


def _keep(value: Any, keep) -> Any:
    if keep is None:
        raise BoundaryError(f"a {type(value).__name__} cannot cross the boundary")
    return keep(value)


def _is_torch_tensor(value: Any) -> bool:
    return type(value).__module__.startswith("torch") and hasattr(value, "detach")


def _is_tabular_mdp(value: Any) -> bool:
    kind = type(value)
    return kind.__name__ == "TabularMDP" and kind.__module__.startswith("envs")


# ----------------------------------------------------------------------------------------
# Framing: a 4-byte big-endian length, then the JSON document in UTF-8.


def dumps(message: Any) -> bytes:
    body = json.dumps(message, allow_nan=True, separators=(",", ":")).encode("utf-8")
    if len(body) > MAX_MESSAGE_BYTES:
        raise BoundaryError(f"message of {len(body)} bytes exceeds {MAX_MESSAGE_BYTES}")
    return struct.pack(">I", len(body)) + body


def parse_header(header: bytes) -> int:
    (length,) = struct.unpack(">I", header)
    if length > MAX_MESSAGE_BYTES:
        raise BoundaryError(f"message of {length} bytes exceeds {MAX_MESSAGE_BYTES}")
    return length


def loads(body: bytes) -> Any:
    """Parse one message body: JSON and nothing else."""
    try:
        return json.loads(body.decode("utf-8"), parse_constant=_parse_constant)
    except (ValueError, RecursionError) as error:  # JSONDecodeError and UnicodeDecodeError too
        raise BoundaryError(f"malformed message: {error}") from None


def _parse_constant(name: str) -> float:
    return {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}[name]


# ----------------------------------------------------------------------------------------
# Decoding what a worker sent: strict, data only.


def decode_array(node: Any) -> np.ndarray:
    if not isinstance(node, dict) or set(node) != {"$", "dtype", "shape", "data"}:
        raise BoundaryError("malformed array")
    dtype_text, shape, data = node["dtype"], node["shape"], node["data"]
    if not isinstance(dtype_text, str) or len(dtype_text) > 8:
        raise BoundaryError("malformed array dtype")
    try:
        dtype = np.dtype(dtype_text)
    except TypeError:
        raise BoundaryError(f"unknown array dtype {dtype_text!r}") from None
    if dtype.kind not in _ARRAY_KINDS or dtype.fields is not None or dtype.subdtype is not None:
        raise BoundaryError(f"arrays of dtype {dtype} cannot cross")
    if not isinstance(shape, list) or len(shape) > 32:
        raise BoundaryError("malformed array shape")
    if not all(type(n) is int and 0 <= n <= MAX_NODES * 64 for n in shape):
        raise BoundaryError("malformed array shape")
    if not isinstance(data, str):
        raise BoundaryError("malformed array data")
    try:
        raw = base64.b64decode(data.encode("ascii"), validate=True)
    except (ValueError, UnicodeEncodeError):
        raise BoundaryError("malformed array data") from None
    count = math.prod(shape)
    if count * dtype.itemsize != len(raw):
        raise BoundaryError("array data does not match its shape and dtype")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def decode_from_worker(node: Any, *, make_handle=None) -> Any:
    """Turn a worker's encoded value into plain data (and handles), validating everything."""
    budget = [MAX_NODES]
    return _decode(node, make_handle, 0, budget)


def _decode(node: Any, make_handle, depth: int, budget: list[int]) -> Any:
    budget[0] -= 1
    if budget[0] < 0:
        raise BoundaryError(f"value has more than {MAX_NODES} parts")
    if depth > MAX_DEPTH:
        raise BoundaryError(f"value is nested deeper than {MAX_DEPTH} levels")
    kind = type(node)
    if node is None or kind is bool or kind is int or kind is float:
        return node
    if kind is str:
        if len(node) > MAX_STRING:
            raise BoundaryError("string too long")
        return node
    if kind is list:
        return [_decode(v, make_handle, depth + 1, budget) for v in node]
    if kind is not dict:
        raise BoundaryError(f"unexpected JSON value of type {kind.__name__}")
    tag = node.get("$")
    if tag == "array":
        return decode_array(node)
    if tag in ("tuple", "set"):
        if set(node) != {"$", "v"} or type(node["v"]) is not list:
            raise BoundaryError(f"malformed {tag}")
        items = [_decode(v, make_handle, depth + 1, budget) for v in node["v"]]
        if tag == "tuple":
            return tuple(items)
        try:
            return set(items)
        except TypeError:
            raise BoundaryError("a set holds unhashable values") from None
    if tag == "dict":
        if set(node) != {"$", "items"} or type(node["items"]) is not list:
            raise BoundaryError("malformed dict")
        result = {}
        for pair in node["items"]:
            if type(pair) is not list or len(pair) != 2:
                raise BoundaryError("malformed dict item")
            key = _decode(pair[0], make_handle, depth + 1, budget)
            try:
                hash(key)
            except TypeError:
                raise BoundaryError("a dict key is unhashable") from None
            if _holds_handle(key):
                raise BoundaryError("a dict key cannot hold a handle")
            result[key] = _decode(pair[1], make_handle, depth + 1, budget)
        return result
    if tag == "handle":
        if set(node) != {"$", "id", "type"} or type(node["id"]) is not int:
            raise BoundaryError("malformed handle")
        type_name = node["type"] if type(node["type"]) is str else "object"
        if make_handle is None:
            raise BoundaryError("a handle cannot cross here")
        return make_handle(node["id"], type_name[:100])
    raise BoundaryError(f"unknown value tag {str(tag)[:40]!r}")


def _holds_handle(value: Any) -> bool:
    if isinstance(value, Handle):
        return True
    if isinstance(value, tuple | frozenset):
        return any(_holds_handle(v) for v in value)
    return False


# ----------------------------------------------------------------------------------------
# Decoding what the grader sent: the worker builds specs into live objects.


def decode_from_grader(node: Any, *, build) -> Any:
    """Decode a grader's value on the worker side; ``build(tag, node)`` makes live objects."""
    if isinstance(node, list):
        return [decode_from_grader(v, build=build) for v in node]
    if not isinstance(node, dict):
        return node
    tag = node.get("$")
    if tag == "array":
        return decode_array(node)
    if tag == "tuple":
        return tuple(decode_from_grader(v, build=build) for v in node["v"])
    if tag == "set":
        return {decode_from_grader(v, build=build) for v in node["v"]}
    if tag == "dict":
        return {
            decode_from_grader(k, build=build): decode_from_grader(v, build=build)
            for k, v in node["items"]
        }
    if tag in ("env", "rng", "mdp", "tensor", "control", "handle"):
        return build(tag, node)
    raise BoundaryError(f"unknown value tag {tag!r}")
