"""Reading the project's YAML files safely: the safe subset only (libyaml's C parser when
PyYAML has it: several times faster, the same subset), UTF-8 text only, at most
:data:`MAX_BYTES`, and aliases expanded to at most :data:`MAX_NODES` nodes (an alias bomb —
anchors of anchors — is refused before it is built, not left to exhaust memory).

:class:`ConfigError` is the one error of every configuration file kind (layouts, vehicles,
scenarios, surfaces): one line, ``<file>: element '<name>': field '<field>': <what was
expected>``.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path
from typing import Any

import yaml

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MAX_BYTES = 1_000_000  # a configuration file larger than this is not one
MAX_NODES = 100_000  # YAML nodes after alias expansion (the largest real file has ~2 000)


class ConfigError(ValueError):
    """A configuration file that cannot be used, naming the file, the element (or section)
    and the field that are wrong; its text is one line."""

    def __init__(self, source: str, message: str, element: str | None = None,
                 field: str | None = None) -> None:
        self.source = source
        self.element = element
        self.field = field
        self.message = " ".join(message.split())  # one line, whatever a value held
        where = [source]
        if element is not None:
            where.append(f"element '{element}'")
        if field is not None:
            where.append(f"field '{field}'")
        super().__init__(": ".join([*where, self.message]))


class YamlLimitError(yaml.YAMLError):
    """A document whose aliases would expand beyond :data:`MAX_NODES` nodes."""


def expanded_size(text: str, limit: int = MAX_NODES) -> int:
    """The number of nodes ``text`` holds with every alias expanded (from the parser's
    events, without building anything); YamlLimitError once it passes ``limit``, and
    yaml.YAMLError for a mapping that repeats a key (YAML forbids it; PyYAML would keep the
    last one silently)."""
    sizes: dict[str, int] = {}  # anchor → the size of its node
    # open collections: [anchor, size so far, the keys seen (None: a sequence), next is a key]
    stack: list[list[Any]] = []
    total = 0

    def add(size: int, anchor: str | None) -> None:
        nonlocal total
        if anchor is not None:
            sizes[anchor] = size
        if stack:
            stack[-1][1] += size
            if stack[-1][2] is not None:
                stack[-1][3] = not stack[-1][3]  # a key is followed by its value
        else:
            total += size
        if total + sum(s[1] for s in stack) > limit:
            raise YamlLimitError(f"more than {limit} nodes once its aliases are expanded")

    for event in yaml.parse(text, Loader=_LOADER):
        if isinstance(event, yaml.AliasEvent):
            add(sizes.get(event.anchor, 1), None)
        elif isinstance(event, yaml.ScalarEvent):
            if stack and stack[-1][2] is not None and stack[-1][3] and event.value != "<<":
                if event.value in stack[-1][2]:
                    raise yaml.MarkedYAMLError(problem=f"the key {event.value!r} is repeated",
                                               problem_mark=event.start_mark)
                stack[-1][2].add(event.value)
            add(1, event.anchor)
        elif isinstance(event, yaml.MappingStartEvent | yaml.SequenceStartEvent):
            keys = set() if isinstance(event, yaml.MappingStartEvent) else None
            stack.append([event.anchor, 1, keys, True])
        elif isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
            anchor, size, _, _ = stack.pop()
            add(size, anchor)
    return total


def load_yaml(text: str) -> Any:
    """The document in ``text`` (safe subset, aliases bounded: YamlLimitError)."""
    expanded_size(text)
    return yaml.load(text, Loader=_LOADER)


def read_yaml(path: str | Path) -> Any:
    """The document in the file ``path``; every failure (unreadable, too large, not UTF-8,
    not YAML, an alias bomb) a one-line :class:`ConfigError` naming the file."""
    path = Path(path)
    try:
        with path.open("rb") as f:  # never more than the limit: /dev/zero has no size
            raw = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read: {exc.strerror}") from None
    if len(raw) > MAX_BYTES:
        raise ConfigError(str(path), f"expected a YAML file of at most {MAX_BYTES} bytes")
    try:
        return copy.deepcopy(_parsed(raw))  # a copy: the caller may change what it gets
    except UnicodeDecodeError as exc:
        raise ConfigError(str(path), f"expected UTF-8 text, got byte 0x{raw[exc.start]:02x} "
                                     f"at offset {exc.start} (a binary file?)") from None
    except YamlLimitError as exc:
        raise ConfigError(str(path), f"not a usable YAML file: {exc} (an alias bomb?)"
                          ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "malformed"
        raise ConfigError(str(path), f"not valid YAML{where}: {problem}") from None
    except RecursionError:
        raise ConfigError(str(path), "not a usable YAML file: nested too deeply") from None


@functools.lru_cache(maxsize=32)
def _parsed(raw: bytes) -> Any:
    """The document in a file's bytes, parsed once per content: a run reads its vehicle and
    layout files several times (checks, the build, the config hash), and a study's worker
    thousands of times; keyed on the bytes themselves, so an edited file is read anew."""
    return load_yaml(raw.decode("utf-8"))
