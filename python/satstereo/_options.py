"""The option structs of the C++ library as Python classes.

Each class is made from the struct's one field list (the same that drives the JSON configuration and
the README's tables): its attributes are the C++ field names with the C++ defaults, a section (a
nested struct, such as PipelineConfig.matching) is a dict of its own fields, and a value of a wrong
name or type raises InvalidInputError naming it. ``check()`` runs the struct's Check(); the functions
that take options run it too.
"""

import copy
import keyword

from . import _satstereo as _core


def _field_name(name):
    """The C++ field of a Python name: "lambda_" is "lambda" (a keyword, given as PEP 8 has it)."""
    if name.endswith("_") and keyword.iskeyword(name[:-1]):
        return name[:-1]
    return name


class Options:
    """Base of the option classes: attribute access, ``to_dict()``, ``check()``, equality."""

    _name = ""

    def __init__(self, **values):
        object.__setattr__(self, "_values", _core._options_check[self._name](values, False))

    @classmethod
    def fields(cls):
        """The fields: name, default, unit, min, max, help."""
        return copy.deepcopy(_core._options_schema[cls._name]["fields"])

    def __getattr__(self, key):
        values = object.__getattribute__(self, "_values")
        key = _field_name(key)
        if key in values:
            return values[key]
        raise AttributeError(f"{type(self).__name__} has no field {key!r}")

    def __setattr__(self, key, value):
        merged = dict(self._values)
        merged[_field_name(key)] = value
        object.__setattr__(self, "_values", _core._options_check[self._name](merged, False))

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._values))

    def __eq__(self, other):
        return type(self) is type(other) and self._values == other._values

    def __repr__(self):
        defaults = _core._options_check[self._name]({}, False)
        changed = ", ".join(f"{k}={v!r}" for k, v in self._values.items() if defaults.get(k) != v)
        return f"satstereo.{type(self).__name__}({changed})"

    def to_dict(self):
        """Every field, as the JSON configuration writes it."""
        return copy.deepcopy(self._values)

    def check(self):
        """Raises InvalidInputError naming what the C++ Check() refuses; returns self."""
        _core._options_check[self._name](self._values, True)
        return self


def _docstring(name):
    entry = _core._options_schema[name]
    lines = [entry["doc"], "", "Fields (name = default [unit, range]: meaning):"]
    for f in entry["fields"]:
        unit = f" {f['unit']}" if f["unit"] else ""
        bounds = ""
        if (f["min"] is not None or f["max"] is not None) and (f["min"], f["max"]) != (0.0, 0.0):
            low = "-inf" if f["min"] is None else f["min"]
            high = "inf" if f["max"] is None else f["max"]
            bounds = f", [{low}, {high}]"
        lines.append(f"  {f['name']} = {f['default']!r}{unit}{bounds}: {f['help']}")
    return "\n".join(lines)


def _make(name):
    return type(name, (Options,), {"_name": name, "__doc__": _docstring(name), "__module__": "satstereo"})


NAMES = sorted(_core._options_schema)
CLASSES = {name: _make(name) for name in NAMES}


def _satellite(cls):
    """The matcher the pipeline runs on satellite images (SgmOptions::Satellite(): MGM, census 5 x 5, a
    median of radius 4, uniqueness 20 %, coarse to fine above 256 disparities), not the classic
    SGM defaults of SgmOptions()."""
    return cls(**_core._sgm_satellite())


CLASSES["SgmOptions"].satellite = classmethod(_satellite)

def sgm_values(options, kwargs, left):
    """match()'s SgmOptions values: from an SgmOptions, a dict of its fields, or the pipeline's own
    matching section (PipelineConfig().matching) as a job turns it into SgmOptions (C++
    MatchingConfig::ForTile: its p2_gamma is in steps of the left image's median horizontal
    intensity step)."""
    if isinstance(options, dict) and "many_pairs" in options:
        values = _core._sgm_for_tile(options, left)
        values.update(kwargs)
        return values
    return merged(CLASSES["SgmOptions"], options, kwargs)


def merged(cls, options, kwargs):
    """The dict of `options` (an instance of cls, a dict or None) with `kwargs` over it."""
    if options is None:
        values = {}
    elif isinstance(options, Options):
        if not isinstance(options, cls):
            raise _core.InvalidInputError(f"expected satstereo.{cls.__name__}, got {type(options).__name__}")
        values = options.to_dict()
    elif isinstance(options, dict):
        values = dict(options)
    else:
        raise _core.InvalidInputError(f"options must be a satstereo.{cls.__name__} or a dict")
    values.update(kwargs)
    return values
