"""Scenario parameter files: ROS 2 ``--params-file`` YAML read without ROS, as ROS reads it.

A scenario is one or more YAML files in the ROS 2 form
``<node or /**>: {ros__parameters: {...}}``.  ``load`` merges them in order (``/**`` first,
then the node's own section, file after file) and validates every node's values against the
same specs the nodes declare, so the no-ROS loop and the graph read identical parameters.

Values are typed the way ROS 2's own parameter-file parser (``rcl_yaml_param_parser``, used
by ``--params-file`` and ``-p name:=value``) types them, not the way PyYAML does: a quoted
scalar is a string; a plain scalar is a bool if it is one of y/yes/true/on or n/no/false/off
(in the three capitalisations ROS lists), else an integer if C's ``strtol(s, 0)`` reads all
of it without overflow (so ``0x1f`` and ``010`` = 8 are integers), else a double if
``strtod`` reads all of it without range error (``5e-2``, ``.5``, ``1e3``, ``inf``, ``.nan``;
PyYAML would read ``5e-2`` as a string), else a string.  A sequence must hold one type.

Every name is checked: an unknown parameter or node section, or a recorder parameter (set by
the launcher's options) is refused with the closest known name; a run must have at least one
step; a key given twice in one mapping is refused.  Errors are ``ScenarioError``s with a
one-line message naming the file and line.

Scenario files live in this package's ``config/`` folder and are installed to
``share/quad_bringup/config`` (``config_dir``).
"""
from __future__ import annotations

import copy
import difflib
import math
import os
import re
import sys
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import yaml

from quad_common import graph, registry
from quad_common.parameters import ParameterError
from quad_common.steps import step_count

PACKAGE = 'quad_bringup'

#: The lockstep nodes (their parameters make up the run and its parameter hash).
GRAPH_NODES = graph.GRAPH_NODES
#: The recorder: its parameters are the launcher's options, not a scenario's.
RECORDER_NODE = graph.RECORDER.name
#: Every node a scenario sets parameters for: the lockstep nodes and the sinks other than
#: the recorder (e.g. a visualizer), in node-table order.
SCENARIO_NODES = tuple(n.name for n in graph.NODES if n.name != RECORDER_NODE)

#: Recorder parameters: what sets each of them when the launcher runs the recorder.
RECORDER_HINTS = {
    'storage': 'the launcher sets it: use --storage',
    'bag_path': 'the launcher records into OUT/bag: use --out OUT',
    'stop_after': 'the launcher stops the recording at the run\'s end: use --duration',
    'topics': 'the launcher records every topic of the graph (start the recorder yourself '
              'to record fewer)',
    'metadata_json': 'the launcher stores the resolved parameters itself',
    'run_json': 'the launcher stores the run description itself',
}

#: Parameters every node accepts besides its own specs.
COMMON_NAMES = ('use_sim_time',)


class ScenarioError(ValueError):
    """A scenario file or value that cannot be used; a one-line message saying where."""


# --- where the scenario files are -------------------------------------------------------------
def _source_config() -> Path:
    """``config/`` beside the package (a source checkout or an editable install)."""
    return Path(__file__).resolve().parent.parent / 'config'


def config_dir() -> Path:
    """The folder of the scenario files.

    In order: the copy installed with this very module (``<prefix>/share/quad_bringup/config``
    of the colcon or pip prefix the module lives in, found through the ament index or
    ``sys.prefix``); the source folder beside the package (checkout, editable install); any
    other installed copy the ament index knows.  The installed copy of another prefix comes
    last so that a checkout never reads stale files of an old ``colcon build``.
    """
    here = Path(__file__).resolve()
    installed: list[Path] = []
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            installed.append(Path(get_package_share_directory(PACKAGE)) / 'config')
        except (PackageNotFoundError, ValueError, OSError):  # OSError: no AMENT_PREFIX_PATH
            pass
    except ImportError:  # a plain pip install without ROS: only the prefix and the source
        pass
    installed.append(Path(sys.prefix) / 'share' / PACKAGE / 'config')
    for cfg in installed:  # the prefix holding this module: <prefix>/share/<pkg>/config
        prefix = cfg.parents[2]
        if cfg.is_dir() and prefix in here.parents:
            return cfg
    for cfg in [_source_config(), *installed]:
        if cfg.is_dir():
            return cfg
    return _source_config()


#: The scenario folder when this module was imported (``config_dir()`` looks again).
CONFIG_DIR = config_dir()


def scenario_names() -> list[str]:
    return sorted(f.stem for f in config_dir().glob('*.yaml'))


def scenario_path(name_or_path: str | Path) -> Path:
    """A scenario name (a file in ``config_dir()``) or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') and p.exists():
        return p
    candidate = config_dir() / f'{name_or_path}.yaml'
    if candidate.exists():
        return candidate
    if os.path.lexists(p) and not (p.suffix in ('.yaml', '.yml') and p.is_file()):
        what = ('a folder' if p.is_dir() else 'a file' if p.is_file()
                else 'a special file' if p.exists() else 'a dangling symlink')
        raise ScenarioError(f'--scenario {str(name_or_path)!r} is {what}, not a scenario: give '
                            'a scenario name or a ROS 2 params file ending in .yaml or .yml')
    if p.suffix in ('.yaml', '.yml') or '/' in str(name_or_path):
        raise ScenarioError(f'scenario file {str(name_or_path)!r} does not exist')
    known = scenario_names()
    raise ScenarioError(f'unknown scenario {str(name_or_path)!r}{closest(str(name_or_path), known)}'
                        f' (known: {", ".join(known) or "none"}, in {config_dir()})')


# --- ROS 2 typing of YAML scalars -------------------------------------------------------------
_TRUE = {'Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'}
_FALSE = {'N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'}
#: C strtol with base 0: hex, octal (leading 0) or decimal, optional sign
_INT = re.compile(r'[ \t\n\v\f\r]*[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
#: C strtod: decimal or hex floats, inf/infinity, nan and nan(chars), optional sign
_DEC = re.compile(r'[ \t\n\v\f\r]*[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?')
_HEX = re.compile(r'[ \t\n\v\f\r]*([+-]?)0[xX]((?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)'
                  r'(?:[pP][+-]?[0-9]+)?)')
_SPECIAL = re.compile(r'[ \t\n\v\f\r]*[+-]?(?:inf|infinity|nan(?:\([0-9A-Za-z_]*\))?)',
                      re.IGNORECASE)
#: the YAML spellings rcl adds for infinity and NaN
_YAML_SPECIAL = {'.nan': math.nan, '.NaN': math.nan, '.NAN': math.nan}
for _sign, _v in (('', math.inf), ('+', math.inf), ('-', -math.inf)):
    for _s in ('.inf', '.Inf', '.INF'):
        _YAML_SPECIAL[_sign + _s] = _v
_INT64 = (-2**63, 2**63 - 1)
_SMALLEST_NORMAL = sys.float_info.min


def _strtod(text: str) -> float | None:
    """``strtod`` over the whole text with errno 0, else None (overflow and underflow set
    ERANGE in glibc, so rcl then keeps the text as a string)."""
    if _SPECIAL.fullmatch(text):
        return float(text.strip().split('(')[0])
    m = _HEX.fullmatch(text)
    if m:
        body = m.group(2)
        value = float.fromhex(('-' if m.group(1) == '-' else '') + '0x' + body
                              + ('' if 'p' in body.lower() else 'p0'))
        mantissa_zero = not any(c not in '0.' for c in body.lower().split('p')[0])
    elif _DEC.fullmatch(text):
        value = float(text)
        mantissa_zero = not any(c in '123456789' for c in re.split('[eE]', text)[0])
    else:
        return None
    if math.isinf(value) or (abs(value) < _SMALLEST_NORMAL and not mantissa_zero):
        return None  # ERANGE
    return value


def _strtol(text: str) -> int:
    """``strtol(text, NULL, 0)`` of a text ``_INT`` matches in full (no range limit)."""
    s = text.lstrip(' \t\n\v\f\r')
    sign = -1 if s[0] == '-' else 1
    body = s[1:] if s[0] in '+-' else s
    if body[:2] in ('0x', '0X'):
        return sign * int(body[2:], 16)
    return sign * int(body, 8 if body[0] == '0' else 10)


def ros_scalar(text: str, quoted: bool = False) -> Any:
    """The value rcl_yaml_param_parser gives a scalar (see the module docstring)."""
    if quoted:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if text and _INT.fullmatch(text):
        value = _strtol(text)
        if _INT64[0] <= value <= _INT64[1]:  # else ERANGE: rcl tries a double
            return value
    if text in _YAML_SPECIAL:
        return _YAML_SPECIAL[text]
    value = _strtod(text) if text else None
    return text if value is None else value


class _RosParamsLoader(yaml.SafeLoader):
    """PyYAML's safe loader with every scalar typed by ``ros_scalar`` (no YAML 1.1 implicit
    types, no null: an empty value is an error, as in rcl)."""


_RosParamsLoader.yaml_implicit_resolvers = {}


def _construct_scalar(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> Any:
    text = loader.construct_scalar(node)
    quoted = node.style in ('"', "'")
    if not quoted and text == '':
        raise ScenarioError(f'line {node.start_mark.line + 1}: no value')
    return ros_scalar(text, quoted)


def _construct_sequence(loader: yaml.SafeLoader, node: yaml.SequenceNode) -> list:
    items = loader.construct_sequence(node, deep=True)
    kinds = {_kind(v) for v in items}
    if len(kinds) > 1:
        raise ScenarioError(f'line {node.start_mark.line + 1}: a sequence of mixed types '
                            f'({" and ".join(sorted(kinds))}); ROS 2 needs one type, '
                            'e.g. write 1.0 instead of 1 in a list of doubles')
    return items


class _Mapping(dict):
    """A YAML mapping that knows the line of each key (for one-line errors)."""

    lines: dict[str, int]


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict:
    out = _Mapping()
    out.lines = {}
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise ScenarioError(f'line {key_node.start_mark.line + 1}: a key must be a name')
        key = str(key_node.value)
        line = key_node.start_mark.line + 1
        if key in out:   # PyYAML keeps the last silently: a typo'd override would go unseen
            raise ScenarioError(f'line {line}: duplicate key {key!r} (first at line '
                                f'{out.lines[key]}): give each name once')
        out[key] = loader.construct_object(value_node, deep=True)
        out.lines[key] = line
    return out


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return 'bool'
    if isinstance(v, int):
        return 'integer'
    if isinstance(v, float):
        return 'double'
    if isinstance(v, str):
        return 'string'
    return type(v).__name__


_RosParamsLoader.add_constructor('tag:yaml.org,2002:str', _construct_scalar)
_RosParamsLoader.add_constructor('tag:yaml.org,2002:seq', _construct_sequence)
_RosParamsLoader.add_constructor('tag:yaml.org,2002:map', _construct_mapping)


def _yaml_error_line(exc: yaml.YAMLError) -> str:
    """One line from a PyYAML error: 'line N, column M: <problem> (<context> at line K)'."""
    mark = getattr(exc, 'problem_mark', None) or getattr(exc, 'context_mark', None)
    problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
    where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark is not None else ''
    context, cmark = getattr(exc, 'context', None), getattr(exc, 'context_mark', None)
    also = f' ({context} at line {cmark.line + 1})' if context and cmark is not None else ''
    return f'{where}{problem}{also}'


def load_yaml(text: str, source: str) -> Any:
    """Parse ``text`` as rcl would; ScenarioError('<source>: line N: ...') otherwise."""
    try:
        return yaml.load(text, Loader=_RosParamsLoader)  # noqa: S506 - a safe loader
    except ScenarioError as exc:
        raise ScenarioError(f'{source}: {exc}') from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{source}: invalid YAML at {_yaml_error_line(exc)}') from None


def parse_value(text: str, what: str = 'value') -> Any:
    """A ``NAME=VALUE`` value read as ``-p NAME:=VALUE`` would be."""
    if text.strip() == '':
        raise ScenarioError(f'{what}: no value')
    return load_yaml(text, what)


def parse_assignment(item: str, option: str = '--set') -> tuple[str, Any]:
    """``'NAME=VALUE'`` -> (name, typed value); one-line ScenarioError otherwise."""
    name, sep, value = item.partition('=')
    name = name.strip()
    if not sep or not name:
        raise ScenarioError(f'{option} {item!r}: expected NAME=VALUE with a parameter name')
    return name, parse_value(value, f'{option} {name}')


# --- files ------------------------------------------------------------------------------------
def _flatten(values: Mapping[str, Any], lines: dict[str, int], prefix: str = ''
             ) -> dict[str, Any]:
    """Nested parameter namespaces ``a: {b: 1}`` as ROS names them: ``a.b``; the line of
    each name goes into ``lines``."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        line = getattr(values, 'lines', {}).get(k)
        if isinstance(v, dict):
            out.update(_flatten(v, lines, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = v
            if line is not None:
                lines[f'{prefix}{k}'] = line
    return out


def _section_node(key: str, path: str) -> str:
    """The node a section applies to ('/**' for every node), by its last name component."""
    last = str(key).strip('/').split('/')[-1] if str(key).strip('/') else ''
    if str(key) in ('/**', '**') or last in ('*', '**'):
        return '/**'
    known = [n.name for n in graph.NODES]
    if last not in known:
        raise ScenarioError(f'{path}: unknown node section {str(key)!r}{closest(last, known)} '
                            f'(nodes: {", ".join(known)}, or /** for every node)')
    if last == RECORDER_NODE:
        raise ScenarioError(f'{path}: section {str(key)!r}: the launcher sets the recorder\'s '
                            'parameters (--storage, --out, --duration); remove the section')
    return last


#: ``_sections`` of files already read, by (path, text, registry generation): a sweep loads
#: the same scenario file for every case (parsing and checking it is most of a case's
#: start-up); the names are checked against the registries, so a law registered or removed
#: since makes the entry stale.
_SECTIONS_CACHE: dict[tuple[str, str, int], dict[str, dict[str, Any]]] = {}


def _sections(path: Path) -> dict[str, dict[str, Any]]:
    """The file's values per node ('/**' for every node), every name checked (a copy of
    the cached result when the file's text is unchanged)."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f'{path}: cannot read parameters: '
                            f'{getattr(exc, "strerror", None) or exc}') from None
    key = (str(path), text, registry.generation())
    if key not in _SECTIONS_CACHE:
        if len(_SECTIONS_CACHE) > 64:
            _SECTIONS_CACHE.clear()
        _SECTIONS_CACHE[key] = _parse_sections(path, text)
    return copy.deepcopy(_SECTIONS_CACHE[key])


def _parse_sections(path: Path, text: str) -> dict[str, dict[str, Any]]:
    """``_sections`` of ``text``, read from ``path``."""
    doc = load_yaml(text, str(path))
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ScenarioError(f'{path}: expected a mapping of node names to ros__parameters')
    out: dict[str, dict[str, Any]] = {}
    for key, body in doc.items():
        where = f'{path}:{doc.lines[key]}' if hasattr(doc, 'lines') else str(path)
        if not isinstance(body, dict) or not isinstance(body.get('ros__parameters', {}), dict):
            raise ScenarioError(f'{where}: section {key!r} has no ros__parameters mapping')
        extra = [k for k in body if k != 'ros__parameters']
        if extra:
            raise ScenarioError(f'{where}: section {key!r}: unexpected key {extra[0]!r} '
                                '(parameters go under ros__parameters)')
        name = _section_node(key, where)
        lines: dict[str, int] = {}
        values = _flatten(body.get('ros__parameters') or {}, lines)
        for pname in values:
            at = f'{path}:{lines[pname]}' if pname in lines else str(path)
            check_names([pname], at)
            if name != '/**' and pname not in COMMON_NAMES and \
                    pname not in {p.name for p in graph.parameter_specs(name)}:
                owners = ', '.join(graph.nodes_declaring(pname))
                raise ScenarioError(f"{at}: '{pname}' is not a parameter of {name} (it is "
                                    f'one of {owners}: move it to that section or to /**)')
        out.setdefault(name, {}).update(values)
    return out


def raw_values(files: Iterable[str | Path]) -> dict[str, dict[str, Any]]:
    """Unvalidated values per node name (and ``/**``), later files overriding earlier;
    unknown names and node sections are refused with the file and line."""
    merged: dict[str, dict[str, Any]] = {}
    for f in files:
        for name, values in _sections(Path(f)).items():
            merged.setdefault(name, {}).update(values)
    return merged


def closest(name: str, known: Iterable[str]) -> str:
    match = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ''


def _known_names() -> dict[str, Any]:
    return graph.all_parameter_specs(SCENARIO_NODES)


def check_names(names: Iterable[str], where: str) -> None:
    """Refuse an unknown or recorder parameter name with the closest known one."""
    known = _known_names()
    for name in names:
        if name in known or name in COMMON_NAMES:
            continue
        if name in RECORDER_HINTS:
            raise ScenarioError(f"{where}: '{name}' is a recorder parameter: "
                                f'{RECORDER_HINTS[name]}')
        raise ScenarioError(f"{where}: unknown parameter '{name}'"
                            f'{closest(name, [*known, *COMMON_NAMES])}')


def check_steps(values: Mapping[str, Any]) -> int:
    """The run's last step N = round(duration / time_step); refuse N < 1 (no step to run).

    The lockstep nodes need the same cross-check on their 'lockstep' group (not done here).
    """
    dt, duration = values['time_step'], values['duration']
    last = step_count(duration, dt)
    if last < 1:
        raise ScenarioError(f"invalid parameter 'duration' = {duration!r}: allowed at least "
                            f'one step: round(duration / time_step) >= 1 at time_step = '
                            f'{dt:g} s (e.g. duration = {dt:g})')
    return last


def load(files: Iterable[str | Path], overrides: Mapping[str, Any] | None = None
         ) -> dict[str, dict[str, Any]]:
    """Validated parameters of every scenario node; ``overrides`` apply to all nodes (like
    /**) and win over the files.  Unknown names are refused (closest known one named)."""
    files = list(files)
    merged = raw_values(files)
    check_names(overrides or {}, 'override')
    common = dict(merged.get('/**', {}))
    out = {}
    for node in SCENARIO_NODES:
        values = {**common, **merged.get(node, {}), **(overrides or {})}
        try:
            out[node] = graph.node_parameters(node, values)
        except ParameterError as exc:
            raise ScenarioError(f'{node}: {exc}') from None
    for node in GRAPH_NODES:
        check_steps(out[node])
    return out


def flat(params: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """One dict of every lockstep parameter (nodes share names only for shared quantities)."""
    out: dict[str, Any] = {}
    for node in GRAPH_NODES:
        out.update(params[node])
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


def params_file_text(params: Mapping[str, Mapping[str, Any]], namespace: str = '',
                     nodes: Sequence[str] | None = None) -> str:
    """Resolved parameters as a ROS 2 params file (one section per node)."""
    doc = {}
    for node in nodes or [n for n in SCENARIO_NODES if n in params]:
        key = f'/{namespace.strip("/")}/{node}' if namespace.strip('/') else node
        values = {k: (list(v) if isinstance(v, tuple) else v) for k, v in params[node].items()}
        values['use_sim_time'] = True
        doc[key] = {'ros__parameters': values}
    return yaml.safe_dump(doc, sort_keys=True)


def to_params_file(params: Mapping[str, Mapping[str, Any]], path: str | Path,
                   namespace: str = '') -> None:
    """Write resolved parameters as a ROS 2 params file (one section per node)."""
    Path(path).write_text(params_file_text(params, namespace))


__all__ = ['CONFIG_DIR', 'GRAPH_NODES', 'SCENARIO_NODES', 'ScenarioError', 'check_names', 'closest',
           'check_steps', 'config_dir', 'flat', 'load', 'load_yaml', 'params_file_text',
           'parse_assignment', 'parse_value', 'raw_values', 'ros_scalar', 'scenario_path',
           'to_params_file']
