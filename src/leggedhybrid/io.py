"""Save and load results: JSON (everything inline) or .npz (arrays binary), versioned.

Any dataclass registered with :func:`register` round-trips exactly: floats are
written with ``repr`` (shortest exact form), complex numbers as ``[re, im]``,
numpy arrays with dtype and shape, nested dataclasses, lists, tuples and dicts.

    lh.io.save(result, "gait.json");  same = lh.io.load("gait.json")

The other JSON, the readable view a result's ``to_json()`` and the CLI's ``--json``
print (not for reloading), goes through :func:`plain` and :func:`plain_fields` here too:
every conversion of numpy values, complex numbers and non-finite floats to JSON
lives in this module.
"""
from __future__ import annotations

import dataclasses
import importlib
import json
from pathlib import Path

import numpy as np

__all__ = ["save", "load", "register", "to_jsonable", "from_jsonable", "plain", "plain_fields", "FORMAT_VERSION"]

FORMAT_VERSION = 1
_REGISTRY: dict[str, type] = {}


def register(cls):
    """Class decorator: make a dataclass saveable by name."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls.__name__} is not a dataclass")
    _REGISTRY[cls.__name__] = cls
    return cls


def _encode(obj, arrays):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        name = type(obj).__name__
        if name not in _REGISTRY:
            raise TypeError(f"{name} is not registered with leggedhybrid.io.register")
        return {"__dataclass__": name, "module": type(obj).__module__,
                "fields": {f.name: _encode(getattr(obj, f.name), arrays)
                           for f in dataclasses.fields(obj) if f.metadata.get("save", True)}}
    if isinstance(obj, np.ndarray):
        if arrays is not None and obj.size > 64:
            key = f"a{len(arrays)}"
            arrays[key] = obj
            return {"__npz__": key}
        if np.iscomplexobj(obj):
            return {"__ndarray__": [[float(v.real), float(v.imag)] for v in obj.ravel()],
                    "dtype": str(obj.dtype), "shape": list(obj.shape)}
        return {"__ndarray__": obj.ravel().tolist(), "dtype": str(obj.dtype), "shape": list(obj.shape)}
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (complex, np.complexfloating)):
        return {"__complex__": [float(obj.real), float(obj.imag)]}
    if isinstance(obj, tuple):
        return {"__tuple__": [_encode(v, arrays) for v in obj]}
    if isinstance(obj, list):
        return [_encode(v, arrays) for v in obj]
    if isinstance(obj, dict):
        if all(isinstance(k, str) for k in obj):
            return {"__dict__": {k: _encode(v, arrays) for k, v in obj.items()}}
        return {"__items__": [[_encode(k, arrays), _encode(v, arrays)] for k, v in obj.items()]}
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    raise TypeError(f"cannot save an object of type {type(obj).__name__}")


def _decode(obj, arrays):
    if isinstance(obj, list):
        return [_decode(v, arrays) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if "__dataclass__" in obj:
        name = obj["__dataclass__"]
        module = obj.get("module", "")
        if name not in _REGISTRY and module.startswith("leggedhybrid."):
            importlib.import_module(module)     # registers the type (only this library's modules)
        if name not in _REGISTRY:
            raise ValueError(f"unknown result type {name!r} in file (known: {sorted(_REGISTRY)})")
        cls = _REGISTRY[name]
        kwargs = {k: _decode(v, arrays) for k, v in obj["fields"].items()}
        init = {f.name for f in dataclasses.fields(cls) if f.init}
        inst = cls(**{k: v for k, v in kwargs.items() if k in init})
        for k, v in kwargs.items():
            if k not in init:
                object.__setattr__(inst, k, v)
        return inst
    if "__npz__" in obj:
        return arrays[obj["__npz__"]]
    if "__ndarray__" in obj:
        dtype = np.dtype(obj["dtype"])
        data = obj["__ndarray__"]
        if dtype.kind == "c":
            data = [complex(re, im) for re, im in data]
        return np.array(data, dtype=dtype).reshape(obj["shape"])
    if "__complex__" in obj:
        return complex(*obj["__complex__"])
    if "__tuple__" in obj:
        return tuple(_decode(v, arrays) for v in obj["__tuple__"])
    if "__dict__" in obj:
        return {k: _decode(v, arrays) for k, v in obj["__dict__"].items()}
    if "__items__" in obj:
        return {_decode(k, arrays): _decode(v, arrays) for k, v in obj["__items__"]}
    raise ValueError(f"unrecognised entry in saved file: keys {sorted(obj)}")


def to_jsonable(obj):
    """The JSON-ready structure :func:`save` writes (arrays inline)."""
    return {"format": "leggedhybrid", "version": FORMAT_VERSION, "data": _encode(obj, None)}


def from_jsonable(doc):
    if not isinstance(doc, dict) or doc.get("format") != "leggedhybrid":
        raise ValueError("not a leggedhybrid result file")
    if doc.get("version", 0) > FORMAT_VERSION:
        raise ValueError(f"file format version {doc.get('version')} is newer than this library's {FORMAT_VERSION}")
    return _decode(doc["data"], None)


def plain(obj, *, strict: bool = False):
    """``obj`` as plain JSON types: the readable view behind every ``to_json()`` and the CLI's ``--json``.

    numpy scalars -> Python numbers, arrays and tuples -> (nested) lists, complex numbers -> ``[re, im]``,
    a dataclass -> its ``to_json()`` if it has one, else :func:`plain_fields`. With ``strict`` every
    non-finite float (NaN, inf: "not computed") becomes ``None``, so ``json.dumps(..., allow_nan=False)``
    accepts the result. Lossy (arrays lose dtype and shape, tuples become lists): :func:`save` is the
    exact form.
    """
    if isinstance(obj, dict):
        return {(k.item() if isinstance(k, np.generic) else k): plain(v, strict=strict) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v, strict=strict) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist(), strict=strict)
    if isinstance(obj, np.generic):
        return plain(obj.item(), strict=strict)
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return None if strict and not np.isfinite(obj) else obj
    if isinstance(obj, complex):
        return [plain(obj.real, strict=strict), plain(obj.imag, strict=strict)]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        view = getattr(obj, "to_json", None)
        return plain(view() if callable(view) else plain_fields(obj), strict=strict)
    raise TypeError(f"cannot write an object of type {type(obj).__name__} as JSON")


def plain_fields(obj, *, exclude=(), rename=None, strict: bool = False) -> dict:
    """The fields of dataclass ``obj`` (in declaration order, without ``exclude`` and those not saved), keys
    renamed by ``rename`` ({field: key}), values through :func:`plain`: the whole body of a ``to_json()``
    that only filters or renames fields (a ``to_json`` must not call ``plain(self)``, which calls it)."""
    if not (dataclasses.is_dataclass(obj) and not isinstance(obj, type)):
        raise TypeError(f"plain_fields needs a dataclass instance, got {type(obj).__name__}")
    rename = rename or {}
    names = {f.name for f in dataclasses.fields(obj)}
    unknown = (set(exclude) | set(rename)) - names
    if unknown:
        raise ValueError(f"{type(obj).__name__} has no field(s) {sorted(unknown)} (fields: {sorted(names)})")
    return {rename.get(f.name, f.name): plain(getattr(obj, f.name), strict=strict) for f in dataclasses.fields(obj)
            if f.name not in exclude and f.metadata.get("save", True)}


def save(obj, path) -> Path:
    """Write ``obj`` to ``path`` (``.json`` or ``.npz``); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".json":
        path.write_text(json.dumps(to_jsonable(obj), indent=1))
    elif path.suffix == ".npz":
        arrays: dict = {}
        doc = {"format": "leggedhybrid", "version": FORMAT_VERSION, "data": _encode(obj, arrays)}
        np.savez_compressed(path, __meta__=np.frombuffer(json.dumps(doc).encode(), dtype=np.uint8), **arrays)
    else:
        raise ValueError(f"path must end in .json or .npz, got {path.name!r}")
    return path


def load(path):
    """Read a result written by :func:`save`."""
    path = Path(path)
    if path.suffix == ".json":
        return from_jsonable(json.loads(path.read_text()))
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:
            doc = json.loads(bytes(z["__meta__"]).decode())
            arrays = {k: z[k] for k in z.files if k != "__meta__"}
        if doc.get("format") != "leggedhybrid":
            raise ValueError(f"{path} is not a leggedhybrid result file")
        return _decode(doc["data"], arrays)
    raise ValueError(f"path must end in .json or .npz, got {path.name!r}")


def __dir__():
    """The public names only (not the modules this one imports)."""
    return sorted(__all__)
