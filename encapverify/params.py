"""The parameter model: a parameter file parsed into frozen, exact, validated values.

Every number is the exact decimal the user wrote, held as a :class:`fractions.Fraction`
(``0.07`` is 7/100). Validation lives in this module alone; every message names the file,
the key, the TOML line where it can be found, the value and what would be valid.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

import tomli

from encapverify.errors import CONTROL, ExpressionError, ParamError

LAWS = ("inverse_square", "linear", "exponential", "expression")
SHAPES = ("rectangle", "disk", "polygon")
NOISE_MODES = ("per_sensor", "per_robot", "per_swarm")
SOURCE_KINDS = ("robot", "target", "boundary")


@dataclass(frozen=True)
class SignalLaw:
    """A signal law ``B_s(d)`` for ``0 < d < beta`` (zero beyond). Paper Sec. II, Asm. 3."""

    law: str
    strength: Fraction = Fraction(1)
    scale: Fraction | None = None
    expr: str | None = None
    expression: Any = field(default=None, compare=False, repr=False)
    """The parsed expression tree (:mod:`encapverify.expression`) for ``law = "expression"``."""

    def describe(self) -> str:
        if self.law == "expression":
            return f"expression {self.expr!r} (strength {fmt(self.strength)})"
        if self.law == "exponential":
            return f"exponential (strength {fmt(self.strength)}, scale {fmt(self.scale or 0)})"
        return f"{self.law} (strength {fmt(self.strength)})"


@dataclass(frozen=True)
class Robot:
    """A robot: disk of radius ``r_r`` with ``p`` sensors on its rim. Sec. II, Eq. 1."""

    radius: Fraction
    sensor_angles_deg: tuple[Fraction, ...]
    symmetric: bool
    d_max: Fraction
    r_safe: Fraction
    beta: Fraction
    signal: SignalLaw

    @property
    def p(self) -> int:
        return len(self.sensor_angles_deg)

    def gaps_deg(self) -> tuple[Fraction, ...]:
        """Counter-clockwise angle from each sensor to the next, in degrees."""
        a = self.sensor_angles_deg
        return tuple(((a[(i + 1) % len(a)] - a[i]) % 360) or Fraction(360) for i in range(len(a)))

    @functools.cached_property
    def _half_max_gap(self) -> Fraction:
        if self.symmetric:
            return Fraction(180, self.p)
        return max(self.gaps_deg()) / 2

    def half_max_gap_deg(self) -> Fraction:
        """Half the largest gap between adjacent sensors, in degrees (``pi/p`` when symmetric)."""
        return self._half_max_gap


@dataclass(frozen=True)
class Environment:
    """The convex workspace ``E`` and its boundary line source. Sec. II."""

    shape: str
    r_safe: Fraction
    beta: Fraction
    signal: SignalLaw
    width: Fraction | None = None
    height: Fraction | None = None
    radius: Fraction | None = None
    vertices: tuple[tuple[Fraction, Fraction], ...] = ()

    def polygon(self) -> tuple[tuple[Fraction, Fraction], ...]:
        """Vertices counter-clockwise for a rectangle or polygon (empty for a disk)."""
        if self.shape == "rectangle":
            w, h = self.width, self.height
            assert w is not None and h is not None
            z = Fraction(0)
            return ((z, z), (w, z), (w, h), (z, h))
        return self.vertices


@dataclass(frozen=True)
class Target:
    """A target ``g = (c_g, r_g)`` with its annulus and signal. Sec. II, Eq. 4."""

    name: str
    center: tuple[Fraction, Fraction]
    radius: Fraction
    r_safe: Fraction
    r_encap: Fraction
    beta: Fraction
    required: int
    signal: SignalLaw


@dataclass(frozen=True)
class Swarm:
    count: int
    initial: tuple[tuple[Fraction, Fraction, Fraction], ...] | None = None


@dataclass(frozen=True)
class Noise:
    """Eq. 3 noise, used by the simulator only."""

    level: Fraction = Fraction(0)
    mode: str = "per_sensor"
    truncate: Fraction = Fraction(1)
    truncate_static: Fraction = Fraction(1)
    static_threshold_scale: Fraction = Fraction(1)


@dataclass(frozen=True)
class Simulation:
    steps: int = 3000
    episodes: int = 100
    seed: int = 1
    update_period: tuple[int, ...] = (1,)
    start_offset: tuple[int, ...] = (0,)


@dataclass(frozen=True)
class Controller:
    """Choices where Algorithm 1 is silent (see docs/algorithm.md).

    ``values`` are the keys the file gives explicitly. A key it does not give takes the value of
    the file's ``preset`` (:data:`PRESETS`), else its default; explicit keys override the preset.
    """

    values: tuple[tuple[str, Any], ...] = ()

    def get(self, key: str, default: Any = None) -> Any:
        """The explicit value of ``key``, else the preset's, else ``default``."""
        vals = dict(self.values)
        if key in vals:
            return vals[key]
        return PRESETS[vals.get("preset", "paper")].get(key, default)

    @property
    def preset(self) -> str:
        """The named configuration the options start from (``"paper"`` unless given)."""
        return str(dict(self.values).get("preset", "paper"))

    def effective(self, key: str) -> Any:
        """The value of ``key`` this controller runs with (explicit, preset, or default)."""
        return self.get(key, controller_default(key))

    @property
    def covered_by_preset(self) -> bool:
        """Whether every option that changes a robot's decision equals the preset's value.

        False as soon as an explicit key moves an option away from the preset (docs/algorithm.md,
        "The corrected controller"). Implementation choices (:data:`NOT_DECISIONS`) never count.
        """
        return not self.moved()

    def moved(self) -> tuple[tuple[str, Any], ...]:
        """The explicit decision keys whose value differs from the preset's."""
        base = PRESETS[self.preset]
        return tuple((k, v) for k, v in self.values
                     if k != "preset" and k not in NOT_DECISIONS and v != base.get(k, controller_default(k)))

    def describe(self) -> str:
        """One line on what this controller runs: its preset, and the options moved away from it."""
        what = {"paper": "the paper preset (Algorithm 1 read literally)",
                "corrected": "the corrected preset (certified steps)"}[self.preset]
        moved = self.moved()
        if not moved:
            return what
        return what + ", with " + ", ".join(f"{k} = {option_text(v)}" for k, v in moved)

    def with_preset(self, name: str) -> Controller:
        """This controller with its preset replaced by ``name``; explicit keys still override it."""
        if name not in PRESETS:
            raise ValueError(f"unknown controller preset {name!r}; valid: {', '.join(PRESETS)}")
        vals = dict(self.values)
        vals["preset"] = name
        return Controller(tuple(sorted(vals.items())))


@dataclass(frozen=True)
class Params:
    """A validated parameter file."""

    path: str
    name: str
    robot: Robot
    swarm: Swarm
    environment: Environment
    targets: tuple[Target, ...]
    noise: Noise = Noise()
    simulation: Simulation = Simulation()
    controller: Controller = Controller()
    counterexample: tuple[tuple[str, Any], ...] | None = None
    source_text: str = field(default="", compare=False, repr=False)
    given: frozenset[str] | None = field(default=None, compare=False, repr=False)
    """Every key path the file sets, tables included (``robot``, ``robot.d_max``,
    ``robot.signal.law``, ``targets[0].center``, ``target_defaults.r_safe``): a key absent from
    it took its default. ``None`` when the values were not read from a file."""

    def source(self, kind: str, target: Target | None = None) -> tuple[Fraction, Fraction, SignalLaw]:
        """``(r_safe, beta, law)`` of a source kind (robot / target / boundary)."""
        if kind == "robot":
            return self.robot.r_safe, self.robot.beta, self.robot.signal
        if kind == "boundary":
            e = self.environment
            return e.r_safe, e.beta, e.signal
        t = target or self.targets[0]
        return t.r_safe, t.beta, t.signal


def fmt(x: Fraction | int | Decimal) -> str:
    """An exact number as the shortest decimal that states it, or a fraction."""
    if type(x) is Fraction:
        return _fmt(x.numerator, x.denominator)
    f = Fraction(x)
    return _fmt(f.numerator, f.denominator)


def decimal_places(denominator: int) -> int | None:
    """Decimal places of a fraction with this (reduced) denominator, or ``None`` when its
    expansion does not terminate (a factor other than 2 and 5)."""
    q, twos, fives = denominator, 0, 0
    while q % 2 == 0:
        q //= 2
        twos += 1
    while q % 5 == 0:
        q //= 5
        fives += 1
    return max(twos, fives) if q == 1 else None


SCIENTIFIC = (-6, 16)
"""A decimal whose leading digit has an exponent outside ``[-6, 16)`` is written in exact scientific
form (``1e-12``, ``1.5e20``: every digit kept) rather than with a run of zeros."""


@functools.lru_cache(maxsize=4096)
def _fmt(n: int, d: int) -> str:
    if n == 0:
        return "0"
    if d == 1:
        places = 0
        digits = str(abs(n))
    else:
        dp = decimal_places(d)
        if dp is None:
            return f"{n}/{d}"
        places = dp
        digits = str(abs(n) * (10**places // d))
    sign = "-" if n < 0 else ""
    exponent = len(digits) - 1 - places
    if SCIENTIFIC[0] <= exponent < SCIENTIFIC[1]:
        if places == 0:
            return sign + digits
        text = digits.rjust(places + 1, "0")
        return sign + text[:-places] + "." + text[-places:]
    mantissa = digits.rstrip("0")
    return sign + mantissa[0] + ("." + mantissa[1:] if len(mantissa) > 1 else "") + f"e{exponent}"


# --------------------------------------------------------------------------------------
# Loading


MAX_FILE_BYTES = 1_000_000
"""The largest parameter file read (a million bytes: far beyond any design, and bounded in time)."""
NUMBER_RANGE = (Fraction(1, 10**12), Fraction(10**12))
"""Every number of a parameter file is 0 or has a magnitude in this range (1e-12 to 1e12)."""
MAX_DIGITS = 1000
"""The most significant digits a number may have."""
MAX_NESTING = 64
"""The deepest nesting of arrays and tables read (a parameter file needs 3)."""


def load(path: str | Path) -> Params:
    """Read and validate a parameter file. Raises :class:`ParamError`."""
    import os
    import stat

    p = str(path)
    try:
        with open(path, "rb", opener=lambda f, flags: os.open(f, flags | os.O_NONBLOCK)) as f:
            mode = os.fstat(f.fileno()).st_mode
            if stat.S_ISDIR(mode):
                raise IsADirectoryError
            if not stat.S_ISREG(mode):
                raise ParamError(p, None, "is not a regular file (a pipe, device or socket); give a TOML parameter file") from None
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise ParamError(p, None, f"is larger than {MAX_FILE_BYTES:,} bytes; a parameter file is a few kilobytes")
    except FileNotFoundError:
        raise ParamError(p, None, "no such file; give the path of a TOML parameter file") from None
    except IsADirectoryError:
        raise ParamError(p, None, "is a directory, not a parameter file") from None
    except OSError as exc:
        raise ParamError(p, None, f"cannot be read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ParamError(p, None, "is not UTF-8 text; a TOML parameter file is expected") from None
    return loads(text, p)


def loads(text: str, path: str = "<string>") -> Params:
    """Parse and validate parameter-file text. Raises :class:`ParamError`."""
    if text.startswith("\ufeff"):
        raise ParamError(path, None, "starts with a byte-order mark (U+FEFF), which TOML does not allow; save the "
                                     "file as UTF-8 without one", 1)
    depth = _nesting(text)
    if depth > MAX_NESTING:
        raise ParamError(path, None, f"nests arrays, tables or dotted keys {depth} deep; at most {MAX_NESTING} are read "
                                     "(a parameter file needs 3)")
    try:
        data = tomli.loads(text, parse_float=_decimal)
    except tomli.TOMLDecodeError as exc:
        # tomli: the standard library's tomllib parser, compiled (the same messages, faster)
        line = getattr(exc, "lineno", None)
        raise ParamError(path, _key_at(text, line), f"TOML syntax error: {exc}", line) from None
    except _NumberError as exc:
        line = _line_of_text(text, exc.text)
        raise ParamError(path, _key_at(text, line), f"the number {_clip(exc.text)} {exc.why}", line) from None
    except (ValueError, RecursionError) as exc:  # an integer beyond Python's digit limit, or deep nesting
        long = re.search(r"[0-9_]{4000,}", text)
        if long is not None:
            line = text.count("\n", 0, long.start()) + 1
            raise ParamError(path, _key_at(text, line), f"has an integer of {sum(c.isdigit() for c in long.group())} digits; "
                             "numbers must be 0 or between 1e-12 and 1e12 in magnitude", line) from None
        raise ParamError(path, None, f"cannot be read: {_clip(str(exc))}") from None
    return _Validator(path, text).params(data)


class _NumberError(ValueError):
    def __init__(self, text: str, why: str):
        super().__init__(text)
        self.text = text
        self.why = why


def _decimal(text: str) -> Decimal:
    """A TOML float as an exact Decimal, refused before conversion when its size is out of range."""
    digits = sum(ch.isdigit() for ch in text.split("e")[0].split("E")[0])
    if digits > MAX_DIGITS + 2:
        raise _NumberError(text, f"has {digits} digits; at most {MAX_DIGITS} significant digits are read")
    m = re.search(r"[eE]([+-]?[0-9_]+)$", text)
    if m and len(m.group(1).lstrip("+-").replace("_", "").lstrip("0")) > 3:
        raise _NumberError(text, "has an exponent out of range; numbers must be 0 or between 1e-12 and 1e12 in magnitude")
    value = Decimal(text)
    if value and not (-13 <= value.adjusted() <= 12):
        raise _NumberError(text, "is out of range; numbers must be 0 or between 1e-12 and 1e12 in magnitude")
    return value


def _nesting(text: str) -> int:
    """An upper bound of the nesting depth of arrays, inline tables and dotted keys (brackets and dots
    outside strings and comments), computed without parsing."""
    depth = best = 0
    dots = 0
    in_str: str | None = None
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if in_str:
            if ch == "\\" and in_str == '"':
                i += 2
                continue
            if ch == in_str:
                in_str = None
        elif ch in "\"'":
            in_str = ch
        elif ch == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif ch in "[{":
            depth += 1
            best = max(best, depth)
        elif ch in "]}":
            depth = max(0, depth - 1)
        elif ch == ".":
            if i + 1 < n and not text[i + 1].isdigit() and not (i and text[i - 1].isdigit()):
                dots += 1
                best = max(best, depth + dots)
        elif ch == "\n":
            dots = 0
        i += 1
    return best


def _key_at(text: str, line: int | None) -> str | None:
    """The dotted key written on ``line`` (1-based) of ``text``, with the table it is in
    (``robot.d_max``), read from the text alone, for a message about a value the TOML reader
    refused before any key was known; None when the line holds no plain ``key = value``."""
    if line is None:
        return None
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    m = re.match(r"\s*([A-Za-z0-9_-]+(?:\s*\.\s*[A-Za-z0-9_-]+)*)\s*=", lines[line - 1])
    if m is None:
        return None
    key = re.sub(r"\s+", "", m.group(1))
    for above in reversed(lines[: line - 1]):
        h = re.match(r"\s*\[\[?\s*([A-Za-z0-9_.-]+)\s*\]\]?\s*(#.*)?$", above)
        if h is not None:
            return f"{h.group(1)}.{key}"
    return key


def _line_of_text(text: str, needle: str) -> int | None:
    at = text.find(needle)
    return None if at < 0 else text.count("\n", 0, at) + 1


_TOP = ("name", "robot", "swarm", "environment", "target_defaults", "targets", "noise", "simulation", "controller", "counterexample")
_ROBOT = ("radius", "sensors", "sensor_angles_deg", "d_max", "r_safe", "beta", "signal")
_SWARM = ("count", "initial")
_ENV = ("shape", "width", "height", "radius", "vertices", "r_safe", "beta", "signal")
_TARGET = ("name", "center", "radius", "r_safe", "r_encap", "beta", "required", "signal")
_TARGET_DEFAULTS = tuple(k for k in _TARGET if k not in ("name", "center"))
_NOISE = ("level", "mode", "truncate", "truncate_static", "static_threshold_scale")
_SIM = ("steps", "episodes", "seed", "update_period", "start_offset")
_SIGNAL = ("law", "strength", "scale", "expr")
_COUNTEREXAMPLE = ("lemma", "seed", "episode", "step", "robots", "source", "what", "margin", "found_by", "conclusions",
                   "params_sha256")

CONTROLLER_KEYS: dict[str, tuple[str, ...] | type] = {
    # key: allowed string values (the first is the default), or a Python type for numbers/booleans.
    "zero_reading": ("no_source", "beta"),
    "lower_root": ("ignore", "respect"),
    "bracket": ("stronger", "both"),
    "on_sensor": ("both_sides", "sensor"),
    "argmax_ties": ("random", "center", "first"),
    "fallback_ties": ("first", "random"),
    "static_conflict": ("intersect", "stronger"),
    "attract_angle": ("worst_case", "sensor"),
    "encapsulation": ("at_least", "exactly"),
    "hold": ("stay", "repeat"),
    "kernel": ("auto", "numba", "numpy"),
    "grid": ("auto", "always", "never"),
    "min_step": Fraction,
    "run_after_success": bool,
    "robot_avoidance": ("eq14", "certificate", "reciprocal"),
    "boundary_avoidance": ("eq12", "certificate"),
    "target_avoidance": ("eq12", "certificate"),
    "preset": ("paper", "corrected"),
}
"""The ``[controller]`` table: Algorithm 1's open choices (docs/algorithm.md)."""

LITERAL_READINGS: dict[str, tuple[Any, str]] = {
    # key: (the value closest to the paper's text, the words it rests on)
    "zero_reading": ("no_source", "Lemma V.3 (2): a robot has \"at least one sensor outside the influence region\"; a "
                     "silent sensor has no robot within beta_r"),
    "lower_root": ("ignore", "Eq. 14 as printed: 0 <= d <= r_r cos(phi^l - theta) + sqrt(...)"),
    "bracket": ("stronger", "Sec. IV-C: \"phi^k < theta < phi^l such that d_r^l < d_r^k\" (the stronger of the two)"),
    "on_sensor": ("sensor", "Algorithm 1 lines 8 and 15 set theta = phi^k; Eq. 14 is then read at sensor k alone"),
    "argmax_ties": ("random", "Sec. VI: \"The randomness in each simulation is due to the random choice of theta\""),
    "fallback_ties": ("first", "Algorithm 1 lines 7 and 14: k = argmin(Z_r), the first minimiser"),
    "static_conflict": ("stronger", "Algorithm 1 line 2 takes one range Theta_s^avo, for one source s"),
    "attract_angle": ("sensor", "Sec. IV-B: gamma_g is measured from the sensor k \"closest to the target\""),
    "encapsulation": ("exactly", "Eq. 4 and Sec. III: a target is encapsulated by n_g robots"),
    "hold": ("stay", "Sec. VI: robots update \"every 2 global time steps\"; between updates no control is computed"),
    "min_step": (Fraction(0), "Algorithm 1 lines 7 and 14: \"if d = 0\""),
    "run_after_success": (False, "Sec. VI: \"the total time for encapsulating all targets\" ends a run"),
}
"""For each open choice of Algorithm 1 that the Section VI study varies, the reading closest to
the paper's text: the baseline of the study and its tie-break (docs/reproduction.md)."""

STUDY_ALTERNATIVES: dict[str, tuple[Any, ...]] = {
    **{k: tuple(v for v in spec if v != LITERAL_READINGS[k][0])
       for k, spec in CONTROLLER_KEYS.items() if k in LITERAL_READINGS and isinstance(spec, tuple)},
    "min_step": (Fraction(7, 1000),),
    "run_after_success": (True,),
}
"""The other readings the study tries: every other listed value; for ``min_step`` one tenth of
the reference ``d_max``, for ``run_after_success`` running on for the whole 3000 steps."""

NOT_DECISIONS = ("kernel", "grid", "run_after_success")
"""Controller keys that change no robot's decision (the implementation, the neighbour search,
running on after success): they never take a run outside its preset."""

def controller_default(key: str) -> Any:
    """The default of a ``[controller]`` key (the first listed value, 0 or false)."""
    spec = CONTROLLER_KEYS[key]
    if isinstance(spec, tuple):
        return spec[0]
    return Fraction(0) if spec is Fraction else False


_DECISIONS = tuple(k for k in CONTROLLER_KEYS if k != "preset" and k not in NOT_DECISIONS)
_FIRST = {k: controller_default(k) for k in _DECISIONS}

PRESETS: dict[str, dict[str, Any]] = {
    "paper": {**_FIRST, **{k: v for k, (v, _) in LITERAL_READINGS.items() if k in _DECISIONS}},
    "corrected": {**_FIRST, "robot_avoidance": "reciprocal", "boundary_avoidance": "certificate",
                  "target_avoidance": "certificate"},
}
"""Named controller configurations (``controller.preset``, ``--controller``): the value of every
option that changes a robot's decision. ``"paper"`` (what a file without ``[controller]`` runs) is
Algorithm 1 as the Section VI study chose it (``encapverify experiment readings``,
docs/reproduction.md): every option at its literal reading (:data:`LITERAL_READINGS`), which no
other reading beat; ``tests/test_preset_study.py`` recomputes that choice from the committed
evidence. ``"corrected"`` is every option at its first-listed value with Eqs. 13-14 replaced by
the reciprocal robot certificate and every step bounded by the boundary and target certificates too
(docs/algorithm.md, "The corrected controller")."""


def option_text(value: Any) -> str:
    """A ``[controller]`` value as a file writes it: ``sensor``, ``0.007``, ``true``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Fraction):
        return fmt(value)
    return str(value)


def theorem_gap(params: Params) -> tuple[str, ...]:
    """What keeps the corrected theory's theorems (docs/theory.md) from covering runs of
    ``params``, each as ``key = value``: every decision option whose effective value differs from
    the corrected preset's (whatever preset the file names; :data:`NOT_DECISIONS` never count), and
    a noise level other than 0 (the theorems assume noise-free readings). Empty when they cover
    them. Premise ``corrected.model`` and ``encapverify.covered_by_theorem`` read this."""
    c = params.controller
    base = PRESETS["corrected"]
    gap = [f"controller.{k} = {option_text(c.effective(k))}" for k in _DECISIONS if c.effective(k) != base[k]]
    if params.noise.level != 0:
        gap.append(f"noise.level = {fmt(params.noise.level)}")
    return tuple(gap)


def with_controller_preset(params: Params, name: str) -> Params:
    """``params`` with ``controller.preset = name`` (``--controller``); the file's explicit keys
    still override the preset. The source text is dropped: it no longer describes the run."""
    return replace(params, controller=params.controller.with_preset(name), source_text="")

MAX_TARGETS = 10_000
MAX_ROBOTS = 1_000_000
MAX_STEPS = 10_000_000
"""The largest ``simulation.steps`` (and ``counterexample.step``)."""
MAX_EPISODES = 10_000_000
MAX_SEED = 2**63 - 1
"""Seeds (``simulation.seed``, ``counterexample.seed``) are whole numbers from 0 to 2^63 - 1."""


_BARE_KEY = re.compile(r"[A-Za-z0-9_\-]+")
KeyPath = tuple[str | int, ...]


_ESCAPES = {"b": "\b", "t": "\t", "n": "\n", "f": "\f", "r": "\r", "e": "\x1b", '"': '"', "\\": "\\"}


def _unescape(raw: str) -> str:
    """A TOML basic string's text with its escapes read (``\\"``, ``\\u00e9``, ...); an invalid
    escape, which the TOML reader has refused already, is kept as written."""
    def one(m: re.Match[str]) -> str:
        e = m.group(1)
        if e[0] in "uUx":
            try:
                return chr(int(e[1:], 16))
            except ValueError:
                return m.group(0)
        return _ESCAPES.get(e, m.group(0))

    return re.sub(r"\\(u[0-9a-fA-F]{4}|U[0-9a-fA-F]{8}|x[0-9a-fA-F]{2}|.)", one, raw)


def _toml_key(line: str, i: int) -> tuple[list[str], int] | None:
    """The dotted key starting at ``line[i]`` (bare, "basic" or 'literal' parts) and where it ends."""
    parts: list[str] = []
    n = len(line)
    while True:
        while i < n and line[i] in " \t":
            i += 1
        if i >= n:
            return None
        ch = line[i]
        if ch == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            if j >= n:
                return None
            parts.append(_unescape(line[i + 1: j]))
            i = j + 1
        elif ch == "'":
            j = line.find("'", i + 1)
            if j < 0:
                return None
            parts.append(line[i + 1: j])
            i = j + 1
        else:
            m = _BARE_KEY.match(line, i)
            if m is None:
                return None
            parts.append(m.group())
            i = m.end()
        while i < n and line[i] in " \t":
            i += 1
        if i < n and line[i] == ".":
            i += 1
            continue
        return parts, i


class _ValueScan:
    """Where a scan of a TOML value stands between lines: the key the value belongs to, the index
    of the current element of every bracket still open (None inside an inline table, whose
    elements are not indexed), the multi-line string still open, and whether the next
    character starts an element."""

    def __init__(self, base: KeyPath = ()):
        self.base = base
        self.stack: list[int | None] = []
        self.open_string: str | None = None
        self.expect = False

    @property
    def open(self) -> bool:
        return bool(self.stack) or self.open_string is not None


def _toml_lines(text: str) -> list[str]:
    """The lines of a TOML text: split at LF (a CRLF's CR is left as trailing blank), not at the
    other characters Python's ``splitlines`` breaks at (U+2028, U+0085, ...), which TOML reads as
    ordinary characters."""
    return [line.removesuffix("\r") for line in text.split("\n")]


def _multiline_end(line: str, i: int, delim: str) -> int:
    """Where a multi-line string opened with ``delim`` ends in ``line[i:]`` (just past its closing
    run of quotes, which may hold one or two of the string's own), or -1: in a basic string a
    quote after an odd number of backslashes is escaped."""
    j = i
    while True:
        j = line.find(delim, j)
        if j < 0:
            return -1
        if delim == '"""':
            k = j
            while k > i and line[k - 1] == "\\":
                k -= 1
            if (j - k) % 2:
                j += 1
                continue
        k = j
        while k < len(line) and line[k] == delim[0]:
            k += 1
        return k


def _scan_value(line: str, i: int, no: int, scan: _ValueScan, out: dict[KeyPath, int]) -> None:
    """Scan ``line[i:]`` (line ``no``) of a value, recording in ``out`` the line where each array
    element starts (``("swarm", "initial", 3)``), skipping strings and comments."""
    n = len(line)
    while i < n:
        if scan.open_string is not None:
            j = _multiline_end(line, i, scan.open_string)
            if j < 0:
                return
            i, scan.open_string = j, None
            continue
        ch = line[i]
        if ch in " \t":
            i += 1
            continue
        if ch == "#":
            return
        if scan.expect and ch != "]":
            if None not in scan.stack:
                out.setdefault((*scan.base, *(k for k in scan.stack if k is not None)), no)
            scan.expect = False
        if line.startswith('"""', i) or line.startswith("'''", i):
            scan.open_string = line[i: i + 3]
            i += 3
            continue
        if ch == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            i = j + 1
            continue
        if ch == "'":
            j = line.find("'", i + 1)
            i = n if j < 0 else j + 1
            continue
        if ch == "[":
            scan.stack.append(0)
            scan.expect = True
        elif ch == "{":
            scan.stack.append(None)
        elif ch in "]}":
            if scan.stack:
                scan.stack.pop()
        elif ch == "," and scan.stack and scan.stack[-1] is not None:
            scan.stack[-1] += 1
            scan.expect = True
        i += 1


def _in_arrays(path: tuple[str, ...], counts: Mapping[tuple[str, ...], int]) -> KeyPath:
    """``path`` with the index of the latest element after every array of tables it passes."""
    out: list[str | int] = []
    for k in range(len(path)):
        out.append(path[k])
        if path[: k + 1] in counts:
            out.append(counts[path[: k + 1]])
    return tuple(out)


@functools.lru_cache(maxsize=16)
def key_lines(text: str) -> dict[KeyPath, int]:
    """The line of every table header and key of a TOML text: ``("robot", "d_max")``, the
    ``k``-th ``[[targets]]`` as ``("targets", k)`` (and its keys below it), each prefix of a dotted
    key, and the line where each element of an array value starts (``("swarm", "initial", 3)``;
    not inside inline tables). Lines inside multi-line values and strings are not read as keys."""
    out: dict[KeyPath, int] = {}
    counts: dict[tuple[str, ...], int] = {}
    current: KeyPath = ()
    scan = _ValueScan()
    for no, line in enumerate(_toml_lines(text), start=1):
        i = 0
        if not scan.open:
            stripped = line.lstrip()
            i = len(line) - len(stripped)
            if stripped.startswith("[["):
                r = _toml_key(line, i + 2)
                if r is not None and line.startswith("]]", r[1]):
                    path = tuple(r[0])
                    counts[path] = counts.get(path, -1) + 1
                    current = (*_in_arrays(path[:-1], counts), path[-1], counts[path])
                    for k in range(1, len(current) + 1):
                        out.setdefault(current[:k], no)
                continue
            if stripped.startswith("["):
                r = _toml_key(line, i + 1)
                if r is not None and line.startswith("]", r[1]):
                    current = _in_arrays(tuple(r[0]), counts)
                    for k in range(1, len(current) + 1):
                        out.setdefault(current[:k], no)
                continue
            if not stripped or stripped.startswith("#"):
                continue
            r = _toml_key(line, i)
            if r is None or not line.startswith("=", r[1]):
                continue
            full = (*current, *r[0])
            for k in range(len(current) + 1, len(full) + 1):
                out.setdefault(full[:k], no)
            i = r[1] + 1
            scan = _ValueScan(full)
        _scan_value(line, i, no, scan, out)
    return out


def key_line(text: str, key: str) -> int | None:
    """The line of ``key`` (``robot.d_max``, ``targets[1].center``, ``swarm.initial[3]``) in a
    TOML text: of the key itself, else of the nearest enclosing key or table that is written."""
    return path_line(text, key_path(key))


def key_path(key: str) -> KeyPath:
    """The parts of a dotted key as :func:`key_lines` names them (``targets[1].center`` is
    ``("targets", 1, "center")``); a part holding ``.``, ``[`` or ``]`` needs :func:`path_line`."""
    return tuple(int(p[1:-1]) if p.startswith("[") else p for p in re.findall(r"[^.\[\]]+|\[\d+\]", key))


def path_line(text: str, path: KeyPath) -> int | None:
    """The line of the key or element at ``path`` in a TOML text, else of the nearest enclosing one
    that is written."""
    lines = key_lines(text)
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return None


class _Validator:
    def __init__(self, path: str, text: str):
        self.path = path
        self.text = text

    # -- errors ------------------------------------------------------------------------

    def fail(self, key: str, message: str) -> ParamError:
        return ParamError(self.path, key, message, self.line_of(key))

    def line_of(self, key: str) -> int | None:
        """The TOML line of a dotted key such as ``targets[1].center`` (:func:`key_line`)."""
        return key_line(self.text, key)

    # -- primitives --------------------------------------------------------------------

    def table(self, value: Any, key: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table, got {_show(value)}")
        for k in value:
            if k not in allowed:
                close = difflib.get_close_matches(k, allowed, n=1, cutoff=0.6)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise ParamError(self.path, f"{key}.{k}" if key else k, f"unknown key '{k}'{hint}; valid keys: {', '.join(allowed)}",
                                 path_line(self.text, (*key_path(key), k)))
        return value

    def require(self, tab: Mapping[str, Any], key: str, prefix: str) -> Any:
        if key not in tab:
            raise self.fail(prefix or key, f"missing required key '{key}'" + (f" in [{prefix}]" if prefix else ""))
        return tab[key]

    def number(self, value: Any, key: str, *, low: Fraction | None = None, low_open: bool = False, high: Fraction | None = None, high_open: bool = False) -> Fraction:
        if isinstance(value, bool) or not isinstance(value, (int, Decimal)):
            raise self.fail(key, f"must be a number, got {_show(value)}")
        if type(value) is Decimal:
            if not value.is_finite():
                raise self.fail(key, f"must be a finite number, got {_show(value)}")
            x = _FRACTIONS.get(value)
            if x is None:
                if len(_FRACTIONS) >= 4096:
                    _FRACTIONS.clear()
                x = _FRACTIONS[value] = Fraction(*value.as_integer_ratio())
        else:
            x = Fraction(value)
        if x and not NUMBER_RANGE[0] <= abs(x) <= NUMBER_RANGE[1]:
            raise self.fail(key, f"is {_clip(_number_text(value))}; numbers must be 0 or between 1e-12 and 1e12 in magnitude")
        if (low is not None and (x < low or (low_open and x == low))) or (high is not None and (x > high or (high_open and x == high))):
            raise self.fail(key, f"is {fmt(x)}; it must be {_range_text(low, low_open, high, high_open)}")
        return x

    def positive(self, value: Any, key: str) -> Fraction:
        x = self.number(value, key)
        if x.numerator <= 0:
            raise self.fail(key, f"is {fmt(x)}; it must be {_range_text(Fraction(0), True, None, False)}")
        return x

    def integer(self, value: Any, key: str, *, low: int, high: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, Decimal) and value.is_finite() and value == value.to_integral_value():
                raise self.fail(key, f"must be a whole number written without a decimal point, got {_show(value)}")
            raise self.fail(key, f"must be a whole number, got {_show(value)}")
        if value < low or (high is not None and value > high):
            rng = f">= {low}" if high is None else f"between {low} and {high}"
            raise self.fail(key, f"is {value}; it must be a whole number {rng}")
        return value

    def string(self, value: Any, key: str, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, got {_show(value)}")
        if choices is not None and value not in choices:
            close = difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
            hint = f" (did you mean \"{close[0]}\"?)" if close else ""
            raise self.fail(key, f"is \"{_clip(value)}\"{hint}; valid values: " + ", ".join(f'"{c}"' for c in choices))
        return value

    def array(self, value: Any, key: str, *, min_len: int = 0) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array, got {_show(value)}")
        if len(value) < min_len:
            raise self.fail(key, f"has {len(value)} entries; at least {min_len} are needed")
        return value

    def point(self, value: Any, key: str, size: int = 2) -> tuple[Fraction, ...]:
        arr = self.array(value, key)
        if len(arr) != size:
            raise self.fail(key, f"must be an array of {size} numbers, got {len(arr)} entries")
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(arr))

    # -- sections ----------------------------------------------------------------------

    def signal(self, value: Any, key: str, default: Mapping[str, Any] | None = None) -> SignalLaw:
        if value is None:
            value = default if default is not None else {"law": "inverse_square"}
        tab = self.table(value, key, _SIGNAL)
        law = self.string(self.require(tab, "law", key), f"{key}.law", LAWS)
        strength = self.number(tab.get("strength", 1), f"{key}.strength")
        scale = None
        expr = None
        expression = None
        extra = {"inverse_square": (), "linear": (), "exponential": ("scale",), "expression": ("expr",)}[law]
        for k in ("scale", "expr"):
            if k in tab and k not in extra:
                raise self.fail(f"{key}.{k}", f"'{k}' does not apply to law \"{law}\"; it is only for " + ("exponential" if k == "scale" else "expression"))
        if law == "exponential":
            scale = self.number(self.require(tab, "scale", key), f"{key}.scale")
            if scale == 0:
                raise self.fail(f"{key}.scale", "is 0; the exponential law's scale must be a non-zero number (positive for a decreasing signal)")
        if law == "expression":
            expr = self.string(self.require(tab, "expr", key), f"{key}.expr")
            from encapverify import expression as _expression

            try:
                expression = _expression.parse(expr)
            except ExpressionError as exc:
                raise self.fail(f"{key}.expr", f"\"{_clip(expr)}\" is not a valid expression: {exc}. Allowed: numbers, d, beta, strength, + - * / ^ **, exp log sqrt, parentheses") from None
        return SignalLaw(law=law, strength=strength, scale=scale, expr=expr, expression=expression)

    def robot(self, value: Any) -> Robot:
        tab = self.table(value, "robot", _ROBOT)
        radius = self.positive(self.require(tab, "radius", "robot"), "robot.radius")
        if "sensors" in tab and "sensor_angles_deg" in tab:
            raise self.fail("robot.sensor_angles_deg", "give either 'sensors' (equally spaced) or 'sensor_angles_deg' (asymmetric placement), not both")
        if "sensors" in tab:
            p = self.integer(tab["sensors"], "robot.sensors", low=1, high=3600)
            angles = _equal_angles(p)
            symmetric = True
        elif "sensor_angles_deg" in tab:
            arr = self.array(tab["sensor_angles_deg"], "robot.sensor_angles_deg", min_len=1)
            if len(arr) > 3600:
                raise self.fail("robot.sensor_angles_deg", f"has {len(arr)} sensors; at most 3600 are supported")
            angles = tuple(self.number(v, f"robot.sensor_angles_deg[{i}]", low=Fraction(0), high=Fraction(360), high_open=True) for i, v in enumerate(arr))
            for i in range(1, len(angles)):
                if angles[i] <= angles[i - 1]:
                    raise self.fail("robot.sensor_angles_deg", f"angles must increase strictly (counter-clockwise from the heading, in [0, 360)); entry {i} ({fmt(angles[i])}) follows {fmt(angles[i - 1])}")
            symmetric = False
        else:
            raise self.fail("robot", "missing 'sensors' (number of equally spaced sensors) or 'sensor_angles_deg' (list of angles in degrees)")
        d_max = self.positive(self.require(tab, "d_max", "robot"), "robot.d_max")
        r_safe = self.positive(self.require(tab, "r_safe", "robot"), "robot.r_safe")
        beta = self.positive(self.require(tab, "beta", "robot"), "robot.beta")
        signal = self.signal(tab.get("signal"), "robot.signal")
        return Robot(radius, angles, symmetric, d_max, r_safe, beta, signal)

    def swarm(self, value: Any) -> Swarm:
        tab = self.table(value, "swarm", _SWARM)
        count = self.integer(self.require(tab, "count", "swarm"), "swarm.count", low=1, high=MAX_ROBOTS)
        initial = None
        if "initial" in tab:
            arr = self.array(tab["initial"], "swarm.initial")
            if len(arr) != count:
                raise self.fail("swarm.initial", f"has {len(arr)} entries but swarm.count is {count}; give one [x, y, heading_deg] per robot")
            initial = tuple(self.point(v, f"swarm.initial[{i}]", 3) for i, v in enumerate(arr))
        return Swarm(count, initial)  # type: ignore[arg-type]

    def environment(self, value: Any) -> Environment:
        tab = self.table(value, "environment", _ENV)
        shape = self.string(self.require(tab, "shape", "environment"), "environment.shape", SHAPES)
        needs = {"rectangle": ("width", "height"), "disk": ("radius",), "polygon": ("vertices",)}[shape]
        for k in ("width", "height", "radius", "vertices"):
            if k in tab and k not in needs:
                raise self.fail(f"environment.{k}", f"'{k}' does not apply to shape \"{shape}\", which takes: {', '.join(needs)}")
        kw: dict[str, Any] = {}
        if shape == "rectangle":
            kw["width"] = self.positive(self.require(tab, "width", "environment"), "environment.width")
            kw["height"] = self.positive(self.require(tab, "height", "environment"), "environment.height")
        elif shape == "disk":
            kw["radius"] = self.positive(self.require(tab, "radius", "environment"), "environment.radius")
        else:
            arr = self.array(self.require(tab, "vertices", "environment"), "environment.vertices", min_len=3)
            kw["vertices"] = tuple(self.point(v, f"environment.vertices[{i}]") for i, v in enumerate(arr))
        r_safe = self.positive(self.require(tab, "r_safe", "environment"), "environment.r_safe")
        beta = self.positive(self.require(tab, "beta", "environment"), "environment.beta")
        signal = self.signal(tab.get("signal"), "environment.signal")
        return Environment(shape=shape, r_safe=r_safe, beta=beta, signal=signal, **kw)

    def targets(self, data: Mapping[str, Any]) -> tuple[Target, ...]:
        defaults = self.table(data.get("target_defaults", {}), "target_defaults", _TARGET_DEFAULTS)
        arr = data.get("targets")
        if arr is None:
            raise self.fail("targets", "missing; add at least one [[targets]] table with 'center' = [x, y]")
        if isinstance(arr, dict):
            raise self.fail("targets", "must be an array of tables: write [[targets]], not [targets]")
        arr = self.array(arr, "targets", min_len=1)
        if len(arr) > MAX_TARGETS:
            raise self.fail("targets", f"has {len(arr)} entries; at most {MAX_TARGETS} are supported")
        out = []
        names: set[str] = set()
        for i, entry in enumerate(arr):
            key = f"targets[{i}]"
            tab = self.table(entry, key, _TARGET)
            merged = {**defaults, **tab}

            def get(k: str, key: str = key, merged: dict[str, Any] = merged) -> Any:
                if k not in merged:
                    raise self.fail(key, f"missing '{k}': set it in this [[targets]] entry or in [target_defaults]")
                return merged[k]

            def where(k: str, key: str = key, tab: Mapping[str, Any] = tab) -> str:
                return f"{key}.{k}" if k in tab else f"target_defaults.{k}"

            name = self.string(tab.get("name", f"t{i + 1}"), f"{key}.name")
            if not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
                raise self.fail(f"{key}.name", f"\"{_clip(name)}\" must be letters, digits, '_' or '-' (it becomes part of check ids)")
            if name in names:
                raise self.fail(f"{key}.name", f"\"{name}\" is used by an earlier target; target names must be unique")
            names.add(name)
            center = self.point(self.require(tab, "center", key), f"{key}.center")
            out.append(Target(
                name=name,
                center=(center[0], center[1]),
                radius=self.positive(get("radius"), where("radius")),
                r_safe=self.positive(get("r_safe"), where("r_safe")),
                r_encap=self.positive(get("r_encap"), where("r_encap")),
                beta=self.positive(get("beta"), where("beta")),
                required=self.integer(get("required"), where("required"), low=1, high=MAX_ROBOTS),
                signal=self.signal(merged.get("signal"), where("signal")),
            ))
        return tuple(out)

    def noise(self, value: Any) -> Noise:
        tab = self.table(value, "noise", _NOISE)
        one, zero = Fraction(1), Fraction(0)
        return Noise(
            level=self.number(tab.get("level", 0), "noise.level", low=zero),
            mode=self.string(tab.get("mode", "per_sensor"), "noise.mode", NOISE_MODES),
            truncate=self.number(tab.get("truncate", 1), "noise.truncate", low=zero, high=one),
            truncate_static=self.number(tab.get("truncate_static", 1), "noise.truncate_static", low=zero, high=one),
            static_threshold_scale=self.number(tab.get("static_threshold_scale", 1), "noise.static_threshold_scale", low=zero, low_open=True),
        )

    def simulation(self, value: Any) -> Simulation:
        tab = self.table(value, "simulation", _SIM)

        def ints(k: str, low: int, default: tuple[int, ...]) -> tuple[int, ...]:
            if k not in tab:
                return default
            arr = self.array(tab[k], f"simulation.{k}", min_len=1)
            return tuple(self.integer(v, f"simulation.{k}[{i}]", low=low, high=1_000_000) for i, v in enumerate(arr))

        return Simulation(
            steps=self.integer(tab.get("steps", 3000), "simulation.steps", low=1, high=MAX_STEPS),
            episodes=self.integer(tab.get("episodes", 100), "simulation.episodes", low=1, high=MAX_EPISODES),
            seed=self.integer(tab.get("seed", 1), "simulation.seed", low=0, high=MAX_SEED),
            update_period=ints("update_period", 1, (1,)),
            start_offset=ints("start_offset", 0, (0,)),
        )

    def controller(self, value: Any) -> Controller:
        tab = self.table(value, "controller", tuple(CONTROLLER_KEYS))
        out: list[tuple[str, Any]] = []
        for k, v in tab.items():
            spec = CONTROLLER_KEYS[k]
            if spec is Fraction:
                out.append((k, self.number(v, f"controller.{k}", low=Fraction(0))))
            elif spec is bool:
                if not isinstance(v, bool):
                    raise self.fail(f"controller.{k}", f"must be true or false, got {_show(v)}")
                out.append((k, v))
            else:
                assert isinstance(spec, tuple)
                out.append((k, self.string(v, f"controller.{k}", spec)))
        return Controller(tuple(sorted(out)))

    def counterexample(self, value: Any) -> tuple[tuple[str, Any], ...]:
        tab = self.table(value, "counterexample", _COUNTEREXAMPLE)
        out: dict[str, Any] = {}
        out["lemma"] = self.string(self.require(tab, "lemma", "counterexample"), "counterexample.lemma", ("safety", "deadlock", "liveness"))
        for k, high in (("seed", MAX_SEED), ("episode", MAX_EPISODES - 1), ("step", MAX_STEPS)):
            out[k] = self.integer(self.require(tab, k, "counterexample"), f"counterexample.{k}", low=0, high=high)
        robots = self.array(tab.get("robots", []), "counterexample.robots")
        out["robots"] = tuple(self.integer(r, f"counterexample.robots[{i}]", low=0, high=MAX_ROBOTS - 1) for i, r in enumerate(robots))
        if len(set(out["robots"])) != len(out["robots"]):
            raise self.fail("counterexample.robots", f"lists a robot twice ({list(out['robots'])}); give each robot index once")
        if "source" in tab:
            src = self.string(tab["source"], "counterexample.source")
            if not re.fullmatch(r"robot|boundary|target [A-Za-z0-9_\-]+", src):
                raise self.fail("counterexample.source", f"is \"{_clip(src)}\"; valid values: \"robot\", \"boundary\" or \"target NAME\"")
            out["source"] = src
        out["what"] = self.string(tab.get("what", ""), "counterexample.what")
        if "margin" in tab:
            out["margin"] = self.number(tab["margin"], "counterexample.margin")
        if "found_by" in tab:
            out["found_by"] = self.string(tab["found_by"], "counterexample.found_by")
        if "conclusions" in tab:
            out["conclusions"] = self.conclusion_names(tab["conclusions"], out["lemma"])
        if "params_sha256" in tab:
            digest = self.string(tab["params_sha256"], "counterexample.params_sha256")
            if not re.fullmatch(r"[0-9a-f]{64}", digest):
                raise self.fail("counterexample.params_sha256", f"is \"{_clip(digest)}\"; it must be 64 lowercase hexadecimal digits "
                                                                 "(the SHA-256 fingerprint `encapverify falsify` writes)")
            out["params_sha256"] = digest
        return tuple(out.items())

    def conclusion_names(self, value: Any, lemma: str) -> tuple[str, ...]:
        """``counterexample.conclusions``: the names ``falsify --conclusions`` was given, ids of
        theorems the monitors check step by step (``theory.STEP_CHECKED``), at least one of ``lemma``'s."""
        from encapverify import theory

        key = "counterexample.conclusions"
        names = tuple(self.string(v, f"{key}[{i}]") for i, v in enumerate(self.array(value, key)))
        if not names:
            raise self.fail(key, "is empty; name at least one theorem checked step by step (valid: "
                            + "; ".join(f"{lemma_} {', '.join(ids)}" for lemma_, ids in theory.STEP_CHECKED.items()) + ")")
        try:
            theory.step_checked(names)
            theory.attacks(lemma, names)
        except ValueError as exc:
            raise self.fail(key, f"is {list(names)}: {exc}") from None
        return names

    def counterexample_fits(self, p: Params) -> None:
        """The ``[counterexample]`` table against the rest of the file: robots of the swarm, a
        step within the run, a source the file has."""
        rec = dict(p.counterexample or ())
        n = p.swarm.count
        for i, r in enumerate(rec.get("robots", ())):
            if r >= n:
                raise self.fail(f"counterexample.robots[{i}]", f"is {r}; robots are numbered 0 to {n - 1} (swarm.count = {n})")
        if rec.get("step", 0) > p.simulation.steps:
            raise self.fail("counterexample.step", f"is {rec['step']}; it must be at most simulation.steps = {p.simulation.steps} "
                                                   "(the recorded run ends there)")
        src = rec.get("source", "")
        if src.startswith("target ") and src[len("target "):] not in {t.name for t in p.targets}:
            raise self.fail("counterexample.source", f"is \"{src}\", but the file has no target named \"{src[len('target '):]}\"; "
                                                     "targets: " + ", ".join(t.name for t in p.targets))

    def params(self, data: Mapping[str, Any]) -> Params:
        self.table(data, "", _TOP)
        # a name from the file's stem drops its leading dots, so that no output it names is hidden
        name = self.string(data["name"] if "name" in data else (Path(self.path).stem.lstrip(".") or "params"), "name")
        robot = self.robot(self.require(data, "robot", ""))
        swarm = self.swarm(self.require(data, "swarm", ""))
        env = self.environment(self.require(data, "environment", ""))
        targets = self.targets(data)
        params = Params(
            path=self.path,
            name=name,
            robot=robot,
            swarm=swarm,
            environment=env,
            targets=targets,
            noise=self.noise(data.get("noise", {})),
            simulation=self.simulation(data.get("simulation", {})),
            controller=self.controller(data.get("controller", {})),
            counterexample=self.counterexample(data["counterexample"]) if "counterexample" in data else None,
            source_text=self.text,
            given=given_keys(data),
        )
        if params.counterexample is not None:
            self.counterexample_fits(params)
        if "name" in data and (not name or name.startswith(".") or re.search(r"[/\\]", name) or CONTROL.search(name)):
            # checked last, so that a file's other errors are reported as before
            raise self.fail("name", f"is \"{_clip(name)}\"; give a non-empty name that does not start with '.' and has "
                                    "no '/', '\\' or control character (it names the files that falsify writes)")
        return params


def given_keys(data: Mapping[str, Any], prefix: str = "") -> frozenset[str]:
    """The key paths a parsed TOML document sets: every table and value, an array of tables by index."""
    out: set[str] = set()
    for k, v in data.items():
        path = f"{prefix}{k}"
        out.add(path)
        if isinstance(v, Mapping):
            out |= given_keys(v, path + ".")
        elif isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v):
            for i, x in enumerate(v):
                out.add(f"{path}[{i}]")
                out |= given_keys(x, f"{path}[{i}].")
    return frozenset(out)


_FRACTIONS: dict[Decimal, Fraction] = {}
"""The exact value of each decimal read, shared by the files of a batch (they repeat values)."""


@functools.lru_cache(maxsize=64)
def _equal_angles(p: int) -> tuple[Fraction, ...]:
    """Directions of ``p`` equally spaced sensors, in degrees from the heading."""
    return tuple(Fraction(360 * k, p) for k in range(p))


def _range_text(low: Fraction | None, low_open: bool, high: Fraction | None, high_open: bool) -> str:
    parts = []
    if low is not None:
        parts.append(("> " if low_open else ">= ") + fmt(low))
    if high is not None:
        parts.append(("< " if high_open else "<= ") + fmt(high))
    return " and ".join(parts) if parts else "a number"


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"the string \"{_clip(value)}\""
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, Decimal):
        return _number_text(value)
    return type(value).__name__ + f" {value}"


def _number_text(value: int | Decimal) -> str:
    """A number read from TOML as TOML spells it: ``3e3``, ``nan``, ``-inf`` (not Decimal's ``3E+3``)."""
    if isinstance(value, Decimal) and not value.is_finite():
        return ("-" if value.is_signed() else "") + ("nan" if value.is_nan() else "inf")
    return str(value).replace("E+", "e").replace("E", "e")


def _clip(s: str, n: int = 60) -> str:
    return s if len(s) <= n else s[: n - 3] + "..."


def cos_deg_float(deg: Fraction) -> float:
    """Float cosine of an angle in degrees (margins and plots only)."""
    return math.cos(math.radians(float(deg)))
