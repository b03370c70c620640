"""Hypothesis strategies built from the models' own annotations, so a new field is covered
without editing the tests."""

from __future__ import annotations

import types
import typing
from typing import Any

from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from fogpilot.schemas import Frame, Message


def _bounds(metadata: list[Any]) -> dict[str, Any]:
    found: dict[str, Any] = {}
    for item in metadata:
        if isinstance(item, FieldInfo):  # Field(...) nested in Annotated inside a container
            found.update(_bounds(list(item.metadata)))
            continue
        for name in ("ge", "le", "gt", "lt", "min_length", "max_length", "pattern"):
            value = getattr(item, name, None)
            if value is not None:
                found[name] = value
    return found


def _for_type(tp: Any, metadata: list[Any]) -> st.SearchStrategy[Any]:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *extra = typing.get_args(tp)
        return _for_type(base, [*metadata, *extra])
    if origin in (typing.Union, types.UnionType):
        return st.one_of([_for_type(arg, metadata) for arg in typing.get_args(tp)])
    if origin is typing.Literal:
        return st.sampled_from(typing.get_args(tp))
    if origin is dict:
        key_tp, value_tp = typing.get_args(tp)
        return st.dictionaries(_for_type(key_tp, []), _for_type(value_tp, []), max_size=4)
    b = _bounds(metadata)
    if tp is type(None):
        return st.none()
    if tp is bool:
        return st.booleans()
    if tp is int:
        return st.integers(min_value=b.get("ge", -(2**63)), max_value=b.get("le", 2**63 - 1))
    if tp is float:
        return st.floats(
            min_value=b.get("ge"), max_value=b.get("le"), allow_nan=False, allow_infinity=False
        )
    if tp is str:
        if "pattern" in b:
            return st.from_regex(b["pattern"], fullmatch=True)
        return st.text(max_size=b.get("max_length", 40))
    if tp is bytes:
        return st.binary(min_size=b.get("min_length", 0), max_size=64)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return model_strategy(tp)
    raise NotImplementedError(f"no strategy for {tp!r}")


def _field(info: FieldInfo) -> st.SearchStrategy[Any]:
    return _for_type(info.annotation, list(info.metadata))


def model_strategy(model: type[BaseModel]) -> st.SearchStrategy[Any]:
    """Instances of ``model``; fields with defaults are sometimes left out."""
    if model is Frame:
        return _frames()
    required = {n: _field(f) for n, f in model.model_fields.items() if f.is_required()}
    optional = {n: _field(f) for n, f in model.model_fields.items() if not f.is_required()}
    return (
        st.fixed_dictionaries(required, optional=optional)
        .map(lambda fields: _try_validate(model, fields))
        .filter(lambda m: m is not None)
    )


def _try_validate(model: type[BaseModel], fields: dict[str, Any]) -> BaseModel | None:
    """Field-wise valid values can still break a cross-field rule (hover needs z)."""
    try:
        return model.model_validate(fields)
    except ValidationError:
        return None


@st.composite
def _frames(draw: st.DrawFn) -> Frame:
    width = draw(st.integers(1, 16))
    height = draw(st.integers(1, 16))
    encoding = draw(st.sampled_from(["jpeg", "bgr8"]))
    if encoding == "bgr8":
        data = draw(st.binary(min_size=width * height * 3, max_size=width * height * 3))
    else:
        data = b"\xff\xd8" + draw(st.binary(max_size=64))
    return Frame(
        cam=draw(st.from_regex(r"^[A-Za-z0-9_-]{1,32}$", fullmatch=True)),
        seq=draw(st.integers(0, 2**63 - 1)),
        stamp_ns=draw(st.integers(0, 2**63 - 1)),
        width=width,
        height=height,
        encoding=encoding,
        data=data,
    )


def any_message() -> st.SearchStrategy[Message]:
    from fogpilot.schemas import MESSAGE_TYPES

    return st.one_of([model_strategy(m) for m in MESSAGE_TYPES.values()])
