"""The one reader of every YAML file read on the Python side (sweep specs, ``psofnn plan`` configs), as
strict as the C++ readers of psofnn's own files.

- Files: regular files only (a FIFO, device, socket or directory is refused without being opened for
  reading, so nothing blocks) of at most ``MAX_FILE_BYTES`` (the C++ readers' 64 MiB), UTF-8 text.
- Values: the YAML 1.2 core schema: ``1e9`` and ``2e-5`` are numbers, ``012`` is twelve, only
  ``true``/``false`` (any case form of the spec) are booleans and ``yes``, ``no``, ``on``, ``off`` stay
  strings; ``~``, ``null`` and an empty value are null. No tag beyond the core schema's (``!!str``,
  ``!!int``, ``!!float``, ``!!bool``, ``!!null``, ``!!seq``, ``!!map``): no Python objects, sets,
  timestamps, binaries or merge keys.
- Mappings: a key is a string or an integer and appears once; a duplicate names the key and both lines.
- Size: collections nested at most ``MAX_DEPTH`` levels (aliases counted where they are used), and aliases
  may add at most ``MAX_ALIAS_NODES`` nodes to what the file writes out (no alias bomb).

Every refusal is a ValueError of one line naming the file, the line and the value.
"""
import os
import re
import stat

import yaml

__all__ = ["MAX_FILE_BYTES", "MAX_DEPTH", "MAX_ALIAS_NODES", "read_text", "load_yaml", "load_file"]

#: Largest file read [bytes], the C++ readers' limit (psofnn::io::kMaxFileBytes).
MAX_FILE_BYTES = 64 << 20
#: Deepest nesting of collections, the C++ URDF reader's limit (psofnn::io::kMaxUrdfDepth).
MAX_DEPTH = 64
#: Most nodes that aliases may add to a document by repeating anchored ones.
MAX_ALIAS_NODES = 1_000_000

_BASE = yaml.CSafeLoader if yaml.__with_libyaml__ else yaml.SafeLoader
_TAG = "tag:yaml.org,2002:"
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)"
                    r"|\.(?:nan|NaN|NAN))$")
_BOOLS = {"true": True, "True": True, "TRUE": True, "false": False, "False": False, "FALSE": False}
_NULLS = ("~", "null", "Null", "NULL", "")
_KINDS = {yaml.MappingNode: "a mapping", yaml.SequenceNode: "a list", yaml.ScalarNode: "a scalar"}


def _file_kind(mode):
    for test, kind in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a file"


def read_text(path, what):
    """The UTF-8 text of the regular file ``path``; ValueError naming ``what`` and the path otherwise."""
    where = f"{what} '{path}'"
    try:
        # Non-blocking, so that a FIFO without a writer cannot hang the open before the type check.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except (OSError, ValueError) as e:
        raise ValueError(f"{where}: cannot be opened ({getattr(e, 'strerror', None) or e})") from None
    with os.fdopen(fd, "rb") as f:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise ValueError(f"{where}: is not a regular file ({_file_kind(mode)})")
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise ValueError(f"{where}: is larger than the limit of {MAX_FILE_BYTES >> 20} MiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{where}: is not UTF-8 text (byte {e.start})") from None


class _Refused(Exception):
    """A refusal at a node: its message and where it starts."""

    def __init__(self, node, message):
        super().__init__(message)
        self.mark = node.start_mark


def _scalar(loader, node, parse, kind):
    value = loader.construct_scalar(node)
    try:
        return parse(value)
    except (KeyError, ValueError):
        raise _Refused(node, f"'{value}' is not {kind}") from None


def _integer(text):
    if not _INT.match(text):
        raise ValueError(text)
    base = {"0o": 8, "0x": 16}.get(text[:2], 10)
    return int(text[2:] if base != 10 else text, base)


def _float(text):
    if not _FLOAT.match(text):
        raise ValueError(text)
    body = text.lower()
    return float(body.replace(".", "") if body.lstrip("+-") in (".inf", ".nan") else body)


def _null(text):
    if text not in _NULLS:
        raise ValueError(text)


class _Loader(_BASE):
    yaml_implicit_resolvers = {}
    yaml_constructors = {}
    yaml_multi_constructors = {}

    def construct_mapping(self, node, deep=False):
        mapping, lines = {}, {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise _Refused(key_node, f"a key must be a name, got {_KINDS[type(key_node)]}")
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, bool) or not isinstance(key, (str, int)):
                raise _Refused(key_node, f"a key must be a name (a string or an integer), got {key!r}")
            line = key_node.start_mark.line + 1
            if key in mapping:
                raise _Refused(key_node, f"duplicate key '{key}' (first on line {lines[key]})")
            mapping[key], lines[key] = self.construct_object(value_node, deep=deep), line
        return mapping


def _construct_map(loader, node):
    data = {}
    yield data
    data.update(loader.construct_mapping(node))


def _construct_undefined(_loader, node):
    raise _Refused(node, f"the tag '{node.tag}' is not allowed (plain YAML values only)")


for _tag, _pattern, _first in (("bool", "^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
                               ("null", "^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
                               ("int", _INT.pattern, "-+0123456789"), ("float", _FLOAT.pattern, "-+0123456789.")):
    _Loader.add_implicit_resolver(_TAG + _tag, re.compile(_pattern), list(_first))
for _tag, _constructor in (
        ("str", yaml.constructor.SafeConstructor.construct_yaml_str),
        ("seq", yaml.constructor.SafeConstructor.construct_yaml_seq), ("map", _construct_map),
        ("int", lambda loader, node: _scalar(loader, node, _integer, "an integer")),
        ("float", lambda loader, node: _scalar(loader, node, _float, "a number")),
        ("bool", lambda loader, node: _scalar(loader, node, _BOOLS.__getitem__, "true or false")),
        ("null", lambda loader, node: _scalar(loader, node, _null, "null"))):
    _Loader.add_constructor(_TAG + _tag, _constructor)
_Loader.add_constructor(None, _construct_undefined)


def _check_size(text):
    """Refuses nesting deeper than MAX_DEPTH and aliases adding more than MAX_ALIAS_NODES nodes, from the
    event stream alone (nothing is built, so a bomb costs no memory)."""
    open_nodes = [[None, 0, 0]]  # per open collection: anchor, nodes under it, depth under it
    done, added = {}, 0  # anchor -> (nodes, depth) of its finished node
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            if len(open_nodes) > MAX_DEPTH:
                raise _Refused(event, f"collections nested deeper than {MAX_DEPTH} levels")
            open_nodes.append([event.anchor, 0, 0])
            continue
        if isinstance(event, yaml.ScalarEvent):
            nodes, depth, anchor = 1, 0, event.anchor
        elif isinstance(event, yaml.AliasEvent):
            if event.anchor not in done:
                raise _Refused(event, f"alias '*{event.anchor}' refers to no finished anchor")
            nodes, depth = done[event.anchor]
            anchor, added = None, added + nodes
            if added > MAX_ALIAS_NODES:
                raise _Refused(event, f"aliases expand the document by more than {MAX_ALIAS_NODES} nodes")
            if len(open_nodes) - 1 + depth > MAX_DEPTH:
                raise _Refused(event, f"alias '*{event.anchor}' nests collections deeper than {MAX_DEPTH} levels")
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            anchor, nodes, depth = open_nodes.pop()
            nodes, depth = nodes + 1, depth + 1
        else:
            continue
        if anchor is not None:
            done[anchor] = (nodes, depth)
        parent = open_nodes[-1]
        parent[1], parent[2] = parent[1] + nodes, max(parent[2], depth)


def _one_line(source, mark, message):
    where = f"{source}: line {mark.line + 1}, column {mark.column + 1}" if mark else source
    return f"{where}: {' '.join(str(message).split())}"


def load_yaml(text, source):
    """The value of the single YAML document ``text`` (see the module's docstring); ValueError naming
    ``source``."""
    try:
        _check_size(text)
        loader = _Loader(text)
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except _Refused as e:
        raise ValueError(_one_line(source, e.mark, e)) from None
    except yaml.MarkedYAMLError as e:
        problem = " ".join(filter(None, (e.context, e.problem)))
        raise ValueError(_one_line(source, e.problem_mark, f"invalid YAML: {problem}")) from None
    except yaml.YAMLError as e:
        raise ValueError(_one_line(source, None, f"invalid YAML: {e}")) from None


def load_file(path, what):
    """``load_yaml`` of the file ``path`` read by ``read_text``."""
    return load_yaml(read_text(path, what), str(path))
