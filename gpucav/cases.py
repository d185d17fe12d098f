"""Finding and building cases: ``cases/NAME.py`` exposing ``make_case(**overrides)``."""
from __future__ import annotations

import difflib
import functools
import importlib.util
import inspect
import json
import os
from pathlib import Path
from types import ModuleType

from .config import Case
from .schema import ConfigError, from_dict, set_path


#: where the shipped cases sit inside an installed wheel (pyproject maps the repository's cases/ here)
PACKAGED = "case_files"


def cases_dir() -> Path:
    """The shipped cases: the repository's cases/ in a clone (editable install included),
    gpucav/case_files/ in an installed wheel."""
    here = Path(__file__).resolve().parent
    clone = here.parent / "cases"
    if (here.parent / "pyproject.toml").is_file() and clone.is_dir():
        return clone
    return here / PACKAGED


def case_dirs() -> list[Path]:
    """Where case names are looked up, first match winning: each folder of $GPUCAV_CASES
    (os.pathsep-separated), then the shipped cases.  $GPUCAV_CASES adds cases; one of its
    files named like a shipped case shadows it."""
    env = os.environ.get("GPUCAV_CASES", "")
    extra = [Path(d).expanduser() for d in env.split(os.pathsep) if d.strip()]
    return [*extra, cases_dir()]


def available() -> dict[str, Path]:
    """Case name -> file over every folder of case_dirs() (an earlier folder wins a name), sorted by name."""
    out: dict[str, Path] = {}
    for d in case_dirs():
        if d.is_dir():
            for p in sorted(d.glob("*.py")):
                if not p.stem.startswith("_"):
                    out.setdefault(p.stem, p)
    return dict(sorted(out.items()))


def load_module(name_or_path: str) -> ModuleType:
    """Import a case file by name (cases/NAME.py) or by path."""
    p = Path(name_or_path)
    if not (p.suffix == ".py" and p.is_file()):
        cases = available()
        if name_or_path not in cases:
            close = difflib.get_close_matches(name_or_path, list(cases), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"case: '{name_or_path}' not found{hint}; available: {', '.join(cases) or 'none'}")
        p = cases[name_or_path]
    mod = _exec_file(p)
    if not callable(getattr(mod, "make_case", None)):
        raise ConfigError(f"case: {p} defines no make_case(**overrides)")
    return mod


def _exec_file(p: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"gpucav_case_{p.stem}", p)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def sibling(case_file: str, stem: str) -> ModuleType:
    """The file ``stem``.py beside ``case_file`` (a case or a shared ``_helper``), so that case files reuse each
    other the same way in a clone and in an installed wheel."""
    return _exec_file(Path(case_file).with_name(f"{stem}.py"))


def renamed(base: ModuleType, name: str, description: str):
    """``make_case`` of a case that is ``base``'s run under its own name: the same parameters (``--param``
    and ``gpucav list -v`` see base's signature), the same Case but for name and description."""
    @functools.wraps(base.make_case)
    def make_case(**kwargs) -> Case:
        return base.make_case(**kwargs).replace(name=name, description=description)

    return make_case


def apply_overrides(case: Case, overrides: dict[str, object] | None = None) -> Case:
    """Return ``case`` with dotted-key overrides applied ({'bubble.R0': 5e-6}); values are type-checked."""
    if not overrides:
        return case
    data = case.to_dict()
    for key, value in overrides.items():
        set_path(data, key, value if isinstance(value, str) else _json(value), Case)
    return from_dict(Case, data)


def _json(value) -> str:
    return json.dumps(value)


def parse_sets(items: list[str]) -> dict[str, str]:
    """``['a.b=1', ...]`` -> {'a.b': '1'}; a malformed item is a ConfigError."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"--set: expected key.path=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def case_parameters(mod: ModuleType) -> dict[str, object]:
    """The named keyword parameters of a case file's make_case and their defaults (not **overrides)."""
    sig = inspect.signature(mod.make_case)
    return {n: p.default for n, p in sig.parameters.items()
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.default is not inspect.Parameter.empty}


def _coerce_param(name: str, text: str, default: object) -> object:
    """A --param value as the type of the parameter's default (bool, int, float or str)."""
    try:
        if isinstance(default, bool):
            low = text.strip().lower()
            if low not in ("true", "false", "1", "0"):
                raise ValueError
            return low in ("true", "1")
        if isinstance(default, int):
            return int(text)
        if isinstance(default, float):
            return float(text)
        if isinstance(default, str) or default is None:
            return text
        return json.loads(text)
    except ValueError:
        raise ConfigError(f"--param {name}: expected a {type(default).__name__}, got {text!r}") from None


def parse_params(mod: ModuleType, items: list[str] | dict[str, str]) -> dict[str, object]:
    """``['start=bem_handoff']`` -> make_case keyword arguments, checked against its signature."""
    known = case_parameters(mod)
    pairs = parse_sets(items) if isinstance(items, list) else dict(items or {})
    out, problems = {}, []
    for k, v in pairs.items():
        if k not in known:
            close = difflib.get_close_matches(k, list(known), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            problems.append(f"--param {k}: not a parameter of this case{hint}; "
                            f"parameters: {', '.join(known) or 'none'}")
            continue
        try:
            out[k] = _coerce_param(k, v, known[k])
        except ConfigError as e:
            problems.extend(e.problems)
    if problems:
        raise ConfigError(problems)
    return out


def build(name_or_path: str, overrides: dict[str, object] | None = None,
          params: list[str] | dict[str, str] | None = None) -> Case:
    """Load, parametrise (make_case keyword arguments), override and validate a case; raises ConfigError
    listing every problem."""
    mod = load_module(name_or_path)
    kwargs = parse_params(mod, params or [])
    try:
        case = mod.make_case(**kwargs)
    except (ValueError, TypeError) as e:
        if not kwargs or isinstance(e, ConfigError):
            raise
        raise ConfigError(f"--param: {e}") from None
    if not isinstance(case, Case):
        raise ConfigError(f"case: make_case() of '{name_or_path}' returned {type(case).__name__}, not Case")
    case = apply_overrides(case, overrides)
    return case.checked()


def describe(path: Path) -> str:
    """The case's one-line DESCRIPTION without running make_case."""
    try:
        return getattr(load_module(str(path)), "DESCRIPTION", "").strip().splitlines()[0]
    except Exception as e:  # a broken case file still lists, with its error
        return f"(cannot load: {e})"
