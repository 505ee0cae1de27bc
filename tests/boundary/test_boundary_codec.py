"""The boundary codec: what crosses between grader and worker, and what a worker may not send."""

from __future__ import annotations

import base64
import enum
import json
import math
import struct
from typing import Any

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import envs
from autograder.boundary import (
    MAX_DEPTH,
    MAX_MESSAGE_BYTES,
    MAX_NODES,
    MAX_STRING,
    BoundaryError,
    Control,
    Env,
    Handle,
    Rng,
    Tensor,
    decode_from_grader,
    decode_from_worker,
    dumps,
    encode,
    loads,
    parse_header,
)


def cross(value: Any, *, keep=None, make_handle=None) -> Any:
    """``value`` as the grader sees it after a worker sent it: encode, frame, parse, decode."""
    frame = dumps(encode(value, keep=keep))
    assert parse_header(frame[:4]) == len(frame) - 4
    return decode_from_worker(loads(frame[4:]), make_handle=make_handle)


def assert_same(got: Any, want: Any) -> None:
    """Equal values of the very same types, NaN equal to NaN and arrays equal bit for bit."""
    assert type(got) is type(want), f"{type(got).__name__} is not {type(want).__name__}"
    if isinstance(want, np.ndarray):
        assert got.dtype == want.dtype and got.shape == want.shape
        assert got.tobytes() == want.tobytes()
    elif isinstance(want, float):
        assert repr(got) == repr(want)  # NaN, ±inf and -0.0 included
    elif isinstance(want, list | tuple):
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            assert_same(g, w)
    elif isinstance(want, dict):
        assert list(got) == list(want)
        for key in want:
            assert_same(got[key], want[key])
    else:
        assert got == want


def array_node(dtype: Any = "<f8", shape: Any = (2,), data: Any = None, **extra) -> dict:
    """An encoded array as a worker might send it, valid unless told otherwise."""
    if data is None:
        data = base64.b64encode(b"\0" * 16).decode()
    node = {"$": "array", "dtype": dtype, "shape": list(shape) if isinstance(shape, tuple)
            else shape, "data": data}
    node.update(extra)
    return node


# ----------------------------------------------------------------------------------------
# Round trips of data.


@pytest.mark.parametrize("value", [
    0, -7, 2**80, -(2**70), True, False, None, "", "héllo ✓", "\0 nul",
    0.0, -0.0, 1.5, -1e-300, 1e308, math.nan, math.inf, -math.inf,
], ids=repr)
def test_scalars_round_trip(value):
    """Do plain scalars, NaN and ±inf included, cross with their exact value and type?"""
    assert_same(cross(value), value)


def test_bool_does_not_become_int():
    """Does a bool stay a bool (and an int an int) inside containers?"""
    got = cross([True, 1, False, 0])
    assert [type(v) for v in got] == [bool, int, bool, int]


@pytest.mark.parametrize("value", [
    [],
    (),
    [1, [2, [3, [4.5, None]]]],
    (1, "a", (2.0, (None,))),
    [(), [()], ([],)],
    {"a": 1, "b": [1, 2], "c": {"d": (1, 2)}},
    {1: "one", 2: "two", -3: "minus three"},
    {(0, 1): 0.5, (1, 0): -0.5, ("s", 2): None},
    {True: "t", None: "n", 1.5: "f"},
    {},
], ids=repr)
def test_containers_round_trip(value):
    """Do nested lists, tuples and dicts (int, tuple and other hashable keys) cross unchanged?"""
    assert_same(cross(value), value)


def test_dict_key_order_survives():
    """Does a dict keep the order of its keys across the boundary?"""
    value = {k: k for k in (5, 1, 4, 2, 3)}
    assert list(cross(value)) == [5, 1, 4, 2, 3]


def test_sets_cross_as_sets():
    """Do sets and frozensets (of hashable values, tuples included) arrive as equal sets?"""
    assert cross({1, 2, (3, 4), "x"}) == {1, 2, (3, 4), "x"}
    got = cross(frozenset({1.5, 2.5}))
    assert type(got) is set and got == {1.5, 2.5}
    assert cross(set()) == set()


ARRAYS = [
    np.arange(6, dtype=np.float64).reshape(2, 3),
    np.array([math.nan, math.inf, -math.inf, -0.0]),
    np.linspace(0, 1, 24, dtype=np.float32).reshape(2, 3, 4),
    np.arange(-5, 5, dtype=np.int64),
    np.array([[True, False], [False, True]]),
    np.array([1 + 2j, -3.5j, math.nan + 0j]),
    np.array([1 + 2j], dtype=np.complex64),
    np.array(3.25),
    np.array(7, dtype=np.int64),
    np.array(True),
    np.zeros((0,)),
    np.zeros((3, 0, 2), dtype=np.int64),
    np.array([], dtype=bool),
    np.arange(4, dtype=np.uint8),
    np.arange(4, dtype=np.float16),
    np.arange(4, dtype=">f8"),
]


@pytest.mark.parametrize("array", ARRAYS, ids=lambda a: f"{a.dtype.str}{a.shape}")
def test_arrays_round_trip(array: np.ndarray):
    """Do numeric arrays of every kind and shape (0-d and empty too) cross bit for bit?"""
    assert_same(cross(array), array)


def test_non_contiguous_arrays_cross_as_their_values():
    """Does a strided view (a transpose, a slice) arrive with the values it shows?"""
    base = np.arange(12.0).reshape(3, 4)
    for view in (base.T, base[:, ::2], base[::-1]):
        got = cross(view)
        assert got.shape == view.shape and np.array_equal(got, view)


def test_decoded_arrays_are_writable_copies():
    """Can the grader write into an array it received (not a read-only view of the message)?"""
    got = cross(np.zeros(3))
    got[0] = 1.0
    assert got.flags.writeable and got[0] == 1.0


@pytest.mark.parametrize(("value", "want"), [
    (np.float64(1.5), 1.5),
    (np.float32(0.1), float(np.float32(0.1))),
    (np.int64(-3), -3),
    (np.uint8(255), 255),
    (np.bool_(True), True),
    (np.float64(math.nan), math.nan),
], ids=repr)
def test_numpy_scalars_cross_as_python_scalars(value, want):
    """Does a numpy scalar arrive as the Python scalar of the same value?"""
    assert_same(cross(value), want)


def test_complex_scalars_cross_as_0d_arrays():
    """Do complex numbers (Python and numpy) arrive as 0-d complex arrays?"""
    assert_same(cross(1 + 2j), np.array(1 + 2j))
    assert_same(cross(np.complex64(1 - 1j)), np.array(1 - 1j, dtype=np.complex64))


@pytest.mark.parametrize("tensor", [
    torch.tensor([1.0, 2.0, 3.0], dtype=torch.float64),
    torch.arange(6, dtype=torch.float32).reshape(2, 3),
    torch.tensor(2.5),
    torch.tensor([1, 2], dtype=torch.int64),
    torch.tensor([True, False]),
    torch.zeros(0, 3),
    torch.tensor([1.0, 2.0], requires_grad=True) * 2,
], ids=lambda t: f"{t.dtype}{tuple(t.shape)}")
def test_torch_tensors_cross_as_arrays(tensor: torch.Tensor):
    """Does a torch tensor (even one in an autograd graph) arrive as the equal numpy array?"""
    got = cross(tensor)
    want = tensor.detach().numpy()
    assert_same(got, want)


class Score(float):
    pass


class Steps(list):
    pass


class Count(int):
    pass


class Name(str):
    pass


class Colour(enum.IntEnum):
    RED = 1


@pytest.mark.parametrize(("value", "want"), [
    (Score(0.75), 0.75),
    (Count(4), 4),
    (Name("x"), "x"),
    (Colour.RED, 1),
    (Steps([1, Score(2.5)]), [1, 2.5]),
], ids=repr)
def test_subclasses_cross_as_plain_types(value, want):
    """Do subclasses of float, int, str and list arrive as the plain type, not the subclass?"""
    assert_same(cross(value), want)


class Policy:
    def __call__(self, state):
        return 0


NOT_DATA = [
    object(),
    lambda x: x,
    Policy(),
    print,
    (i for i in range(3)),
    np.array([object()], dtype=object),
    np.array(["a", "b"]),
    np.datetime64("2024-01-01"),
    b"bytes",
    [1, {"nested": object()}],
]


@pytest.mark.parametrize("value", NOT_DATA, ids=lambda v: type(v).__name__)
def test_values_that_are_not_data_are_refused_without_keep(value):
    """Does encoding a function, an object or a non-numeric array without ``keep`` refuse?"""
    with pytest.raises(BoundaryError):
        encode(value)


@pytest.mark.parametrize("value", NOT_DATA, ids=lambda v: type(v).__name__)
def test_values_that_are_not_data_become_handles_with_keep(value):
    """With ``keep``, does a value that is not data arrive as a handle that the grader holds?"""
    kept: list[Any] = []

    def keep(obj):
        kept.append(obj)
        return {"$": "handle", "id": len(kept), "type": type(obj).__name__}

    got = cross(value, keep=keep, make_handle=lambda i, t: Handle(None, i, t, 1))
    handles = got if isinstance(got, Handle) else got[1]["nested"]
    assert isinstance(handles, Handle)
    assert handles.id == 1 and handles.generation == 1
    assert handles.type_name == type(kept[0]).__name__
    assert "kept in the worker" in repr(handles)
    with pytest.raises(BoundaryError, match="not attached"):
        handles(1)


def test_keep_is_called_once_per_value():
    """Are data values around a kept one left alone, and each non-data value kept once?"""
    kept = []

    def keep(obj):
        kept.append(obj)
        return {"$": "handle", "id": len(kept), "type": "function"}

    f, g = (lambda: 1), (lambda: 2)
    got = cross({"f": f, "g": (g, 3)}, keep=keep, make_handle=lambda i, t: (i, t))
    assert kept == [f, g]
    assert got == {"f": (1, "function"), "g": ((2, "function"), 3)}


def test_self_referencing_list_is_refused():
    """Does a list that contains itself raise BoundaryError rather than recursing forever?"""
    loop: list = []
    loop.append(loop)
    with pytest.raises(BoundaryError, match="deeper"):
        encode(loop)


# ----------------------------------------------------------------------------------------
# Hostile messages from a worker: always BoundaryError, never anything else.


HOSTILE_ARRAYS = {
    "object dtype |O": array_node("|O", (2,)),
    "object dtype O": array_node("O", (2,)),
    "structured dtype": array_node("f8,f8", (1,)),
    "named structured dtype": array_node("[('a','<f8')]", (1,)),
    "sub-array dtype": array_node("(2,)f8", (1,)),
    "void dtype": array_node("V16", (1,)),
    "datetime dtype": array_node("<M8", (2,)),
    "unicode dtype": array_node("<U2", (2,)),
    "bytes dtype": array_node("|S8", (2,)),
    "unknown dtype": array_node("<f3", (2,)),
    "long dtype text": array_node("<f8" + " " * 20, (2,)),
    "dtype not a string": array_node(8, (2,)),
    "data shorter than shape": array_node("<f8", (3,)),
    "data longer than shape": array_node("<f8", (1,)),
    "bad base64 characters": array_node(data="!!!!not base64!!!!"),
    "bad base64 padding": array_node(data="AAA"),
    "non-ascii data": array_node(data="AAAAAAAAAAAAAAAAAAAAAA==é"),
    "data not a string": array_node(data=[0, 0]),
    "negative shape": array_node(shape=[-2]),
    "negative shapes cancelling": array_node(shape=[-1, -2]),
    "huge shape": array_node(shape=[2**64]),
    "huge shapes": array_node(shape=[2**40, 2**40]),
    "float in shape": array_node(shape=[2.0]),
    "bool in shape": array_node(shape=[True, True]),
    "string in shape": array_node(shape=["2"]),
    "shape not a list": array_node(shape=2),
    "too many dimensions": array_node(shape=[1] * 33, data=base64.b64encode(b"\0" * 8).decode()),
    "extra field": array_node(order="F"),
    "missing field": {"$": "array", "dtype": "<f8", "shape": [0]},
}


@pytest.mark.parametrize("node", HOSTILE_ARRAYS.values(), ids=HOSTILE_ARRAYS.keys())
def test_hostile_arrays_are_refused(node):
    """Does a malformed or non-numeric array from a worker raise BoundaryError, and only that?"""
    with pytest.raises(BoundaryError):
        decode_from_worker(node)
    with pytest.raises(BoundaryError):
        decode_from_worker([1, {"$": "tuple", "v": [node]}])


@pytest.mark.parametrize("shape", [[0, 2**63], [0, 2**40, 2**40]], ids=str)
def test_empty_array_with_huge_dimension_is_refused(shape):
    """Is an empty array whose other dimensions are absurdly large refused with BoundaryError?"""
    node = array_node("<f8", shape, data="")
    try:
        decode_from_worker(node)
    except BoundaryError:
        return
    pytest.fail("an absurd shape was accepted")


@pytest.mark.parametrize("tag", ["env", "rng", "mdp", "tensor", "control"])
def test_spec_tags_from_a_worker_are_refused(tag):
    """Does a worker sending a spec (env, rng, mdp, tensor, control) get BoundaryError?"""
    specs = {
        "env": Env("rlcourse/CleaningRobot-v0", seed=1),
        "rng": Rng(5),
        "mdp": envs.cleaning_robot_mdp(),
        "tensor": Tensor(np.zeros(2), requires_grad=True),
        "control": Control("anything", {"a": 1}),
    }
    node = encode(specs[tag])
    assert node["$"] == tag
    with pytest.raises(BoundaryError, match="unknown value tag"):
        decode_from_worker(json.loads(json.dumps(node)))
    with pytest.raises(BoundaryError):
        decode_from_worker({"$": tag})


@pytest.mark.parametrize("node", [
    {"$": "pickle", "data": "gASVAAAAAAAAAAA="},
    {"$": "function", "name": "os.system"},
    {"$": "__reduce__"},
    {"$": None},
    {"$": ["array"]},
    {"$": {"nested": 1}},
    {"no tag": 1},
    {},
], ids=repr)
def test_unknown_tags_are_refused(node):
    """Does a dict with an unknown or missing tag raise BoundaryError?"""
    with pytest.raises(BoundaryError, match="unknown value tag"):
        decode_from_worker(node)


HANDLE = {"$": "handle", "id": 1, "type": "function"}


def test_handle_without_make_handle_is_refused():
    """Where no handles are expected, does a worker's handle raise BoundaryError?"""
    with pytest.raises(BoundaryError, match="handle"):
        decode_from_worker(HANDLE)
    with pytest.raises(BoundaryError, match="handle"):
        decode_from_worker({"$": "dict", "items": [["f", HANDLE]]})


@pytest.mark.parametrize("node", [
    {"$": "handle", "id": "1", "type": "function"},
    {"$": "handle", "id": True, "type": "function"},
    {"$": "handle", "id": 1.0, "type": "function"},
    {"$": "handle", "id": 1},
    {"$": "handle", "id": 1, "type": "f", "owner": "grader"},
], ids=repr)
def test_malformed_handles_are_refused(node):
    """Does a handle with a wrong id type or wrong fields raise BoundaryError?"""
    made = []
    with pytest.raises(BoundaryError, match="malformed handle"):
        decode_from_worker(node, make_handle=lambda i, t: made.append(i))
    assert made == []


def test_handle_type_names_are_bounded():
    """Is a handle's type name cut short, and a non-string one replaced by 'object'?"""
    made = []
    decode_from_worker({"$": "handle", "id": 1, "type": "x" * 10_000},
                       make_handle=lambda i, t: made.append(t))
    decode_from_worker({"$": "handle", "id": 2, "type": {"$": "array"}},
                       make_handle=lambda i, t: made.append(t))
    assert made == ["x" * 100, "object"]


def test_handle_as_dict_key_is_refused():
    """Can a worker make a handle a dict key? It must raise BoundaryError."""
    node = {"$": "dict", "items": [[HANDLE, 1]]}
    with pytest.raises(BoundaryError, match="key"):
        decode_from_worker(node, make_handle=lambda i, t: Handle(None, i, t, 1))


@pytest.mark.parametrize("node", [
    {"$": "set", "v": [[1, 2]]},
    {"$": "set", "v": [{"$": "dict", "items": []}]},
    {"$": "set", "v": [{"$": "tuple", "v": [[1]]}]},
    {"$": "set", "v": [{"$": "array", "dtype": "<f8", "shape": [0], "data": ""}]},
], ids=["list", "dict", "tuple holding a list", "array"])
def test_unhashable_set_elements_are_refused(node):
    """Does a set holding an unhashable value raise BoundaryError, not TypeError?"""
    with pytest.raises(BoundaryError, match="unhashable"):
        decode_from_worker(node)


@pytest.mark.parametrize("key", [[1], {"$": "dict", "items": []}, {"$": "set", "v": []}],
                         ids=["list", "dict", "set"])
def test_unhashable_dict_keys_are_refused(key):
    """Does a dict with an unhashable key raise BoundaryError, not TypeError?"""
    with pytest.raises(BoundaryError, match="unhashable"):
        decode_from_worker({"$": "dict", "items": [[key, 1]]})


@pytest.mark.parametrize("node", [
    {"$": "tuple", "v": {"0": 1}},
    {"$": "tuple", "v": [1], "extra": 2},
    {"$": "tuple"},
    {"$": "set", "v": "abc"},
    {"$": "dict", "items": {"a": 1}},
    {"$": "dict", "items": [[1]]},
    {"$": "dict", "items": [[1, 2, 3]]},
    {"$": "dict", "items": [{"$": "tuple", "v": [1, 2]}]},
    {"$": "dict", "items": [], "extra": 1},
], ids=repr)
def test_malformed_containers_are_refused(node):
    """Does a tuple, set or dict with the wrong fields raise BoundaryError?"""
    with pytest.raises(BoundaryError, match="malformed"):
        decode_from_worker(node)


@pytest.mark.parametrize("value", [b"bytes", object(), 1 + 2j, (1, 2), {1, 2}, np.float64(1)],
                         ids=lambda v: type(v).__name__)
def test_values_json_cannot_produce_are_refused(value):
    """Is anything that JSON parsing cannot produce (bytes, tuples, float subclasses) refused?"""
    with pytest.raises(BoundaryError, match="unexpected JSON value"):
        decode_from_worker(value)


def nested_lists(depth: int) -> list:
    node: list = []
    for _ in range(depth):
        node = [node]
    return node


def test_nesting_at_the_limit_crosses_and_deeper_is_refused():
    """Is nesting up to MAX_DEPTH accepted and one level deeper refused, on both sides?"""
    assert cross(nested_lists(MAX_DEPTH)) == nested_lists(MAX_DEPTH)
    with pytest.raises(BoundaryError, match="deeper"):
        decode_from_worker(nested_lists(MAX_DEPTH + 1))
    with pytest.raises(BoundaryError, match="deeper"):
        encode(nested_lists(MAX_DEPTH + 2))
    deep_tuple: Any = 1
    for _ in range(MAX_DEPTH + 1):
        deep_tuple = {"$": "tuple", "v": [deep_tuple]}
    with pytest.raises(BoundaryError, match="deeper"):
        decode_from_worker(deep_tuple)


def test_too_many_parts_are_refused():
    """Does a message with more than MAX_NODES values raise BoundaryError?"""
    with pytest.raises(BoundaryError, match="parts"):
        decode_from_worker([0] * (MAX_NODES + 1))


def test_too_long_strings_are_refused():
    """Is a string longer than MAX_STRING refused, and one at the limit accepted?"""
    assert len(decode_from_worker("x" * MAX_STRING)) == MAX_STRING
    with pytest.raises(BoundaryError, match="too long"):
        decode_from_worker(["x" * (MAX_STRING + 1)])


# ----------------------------------------------------------------------------------------
# Framing.


@pytest.mark.parametrize("body", [
    b"\xff\xfe",
    b'"\xc3("',
    b"",
    b"[1, 2",
    b"{'single': 'quotes'}",
    b"[1] trailing",
    b"nan",
    b"[" * 200_000 + b"]" * 200_000,
], ids=["not utf-8", "bad utf-8 sequence", "empty", "truncated", "single quotes", "trailing",
        "lowercase nan", "deeper than the parser's recursion"])
def test_malformed_bodies_are_refused(body: bytes):
    """Does ``loads`` turn a body that is not UTF-8 JSON into BoundaryError?"""
    with pytest.raises(BoundaryError, match="malformed message"):
        loads(body)


def test_integer_literal_too_long_is_refused():
    """Is a JSON integer longer than Python will convert refused with BoundaryError?"""
    try:
        loads(b"[" + b"9" * 5000 + b"]")
    except BoundaryError:
        return
    pytest.fail("a 5000-digit integer was parsed")


def test_json_constants_parse_as_floats():
    """Do NaN and ±Infinity parse to the float values the grader compares?"""
    got = loads(b"[NaN, Infinity, -Infinity]")
    assert math.isnan(got[0]) and got[1:] == [math.inf, -math.inf]


def test_frames_carry_their_length():
    """Does a frame start with the big-endian length of its UTF-8 body?"""
    frame = dumps({"text": "é"})
    assert frame[:4] == struct.pack(">I", len(frame) - 4)
    assert loads(frame[4:]) == {"text": "é"}


def test_oversize_headers_are_refused():
    """Does a header announcing more than MAX_MESSAGE_BYTES raise BoundaryError?"""
    assert parse_header(struct.pack(">I", MAX_MESSAGE_BYTES)) == MAX_MESSAGE_BYTES
    for length in (MAX_MESSAGE_BYTES + 1, 2**32 - 1):
        with pytest.raises(BoundaryError, match="exceeds"):
            parse_header(struct.pack(">I", length))


# ----------------------------------------------------------------------------------------
# The grader's side: specs the worker builds.


def test_decode_from_grader_hands_specs_to_build():
    """Does the worker-side decoder pass each spec, however nested, to ``build``?"""
    seen = []

    def build(tag, node):
        seen.append(tag)
        return f"<{tag}>"

    value = [Env("rlcourse/CleaningRobot-v0", seed=3, kwargs={"x0": (2, 3)}),
             {"rng": Rng(5)}, (Tensor(np.ones(2)),), envs.cleaning_robot_mdp(),
             Control("pendulum"), np.arange(3)]
    got = decode_from_grader(loads(dumps(encode(value))[4:]), build=build)
    assert seen == ["env", "rng", "tensor", "mdp", "control"]
    assert got[:5] == ["<env>", {"rng": "<rng>"}, ("<tensor>",), "<mdp>", "<control>"]
    assert np.array_equal(got[5], np.arange(3))


def test_specs_encode_their_fields():
    """Do specs carry their fields (seed, kwargs with tuples, float64 tensor) as plain data?"""
    node = encode(Env("rlcourse/CleaningRobot-v0", seed=3, kwargs={"x0": (2, 3)}))
    assert node["seed"] == 3
    assert decode_from_worker(node["kwargs"]) == {"x0": (2, 3)}
    tensor = encode(Tensor([1, 2], requires_grad=True))
    assert tensor["requires_grad"] is True
    assert decode_from_worker(tensor["array"]).dtype == np.float64


# ----------------------------------------------------------------------------------------
# Properties.


floats = st.floats(allow_nan=True, allow_infinity=True)
keys = st.one_of(st.integers(), st.text(max_size=5), st.booleans(),
                 st.tuples(st.integers(), st.text(max_size=3)))
leaves = st.one_of(st.none(), st.booleans(), st.integers(), floats, st.text(max_size=20),
                   st.builds(np.array, st.lists(floats, max_size=4)))
data = st.recursive(
    leaves,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.tuples(inner, inner),
        st.dictionaries(keys, inner, max_size=4),
        st.frozensets(st.integers(), max_size=4),
    ),
    max_leaves=30,
)


def normalised(value: Any) -> Any:
    """What a value should arrive as: frozensets become sets."""
    if isinstance(value, frozenset):
        return set(value)
    if isinstance(value, list):
        return [normalised(v) for v in value]
    if isinstance(value, tuple):
        return tuple(normalised(v) for v in value)
    if isinstance(value, dict):
        return {k: normalised(v) for k, v in value.items()}
    return value


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data)
def test_random_nested_data_round_trips(value):
    """Does any nested mix of scalars, arrays, lists, tuples, dicts and sets cross unchanged?"""
    got = cross(value)
    want = normalised(value)
    if isinstance(want, set):
        assert got == want
    else:
        assert_same_loosely(got, want)


def assert_same_loosely(got: Any, want: Any) -> None:
    """``assert_same``, but comparing sets by equality."""
    if isinstance(want, set):
        assert type(got) is set and got == want
    elif isinstance(want, list | tuple):
        assert type(got) is type(want) and len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            assert_same_loosely(g, w)
    elif isinstance(want, dict):
        assert type(got) is dict and list(got) == list(want)
        for key in want:
            assert_same_loosely(got[key], want[key])
    else:
        assert_same(got, want)


json_leaves = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 100), st.floats(), st.text(max_size=8),
    st.sampled_from(["array", "tuple", "set", "dict", "handle", "env", "rng", "mdp", "<f8",
                     "|O", "|b1", "<c16", "AAAAAAAAAAA=", "", "O", "V8"]),
)
json_trees = st.recursive(
    json_leaves,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(
            st.sampled_from(["$", "v", "items", "dtype", "shape", "data", "id", "type", "x"]),
            inner, max_size=5),
    ),
    max_leaves=25,
)
PLAIN = (type(None), bool, int, float, str, list, tuple, set, dict, np.ndarray, Handle)


def only_plain(value: Any) -> bool:
    if not isinstance(value, PLAIN):
        return False
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biufc" and value.dtype.fields is None
    if isinstance(value, list | tuple | set):
        return all(only_plain(v) for v in value)
    if isinstance(value, dict):
        return all(only_plain(k) and only_plain(v) for k, v in value.items())
    return True


@settings(max_examples=300, deadline=None)
@given(json_trees)
def test_random_json_gives_data_or_boundary_error(tree):
    """Does any JSON a worker might send decode to plain data and handles, or BoundaryError?"""
    try:
        value = decode_from_worker(tree, make_handle=lambda i, t: Handle(None, i, t, 1))
    except BoundaryError:
        return
    assert only_plain(value)
