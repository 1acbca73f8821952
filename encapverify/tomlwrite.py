"""Write a :class:`~encapverify.params.Params` back as a parameter file, exactly.

Every number is written as the exact decimal it is (a fraction whose decimal does not
terminate cannot be written exactly and raises ``ValueError``: round it on purpose first). The
output round-trips: ``params.loads(dumps(p)) == p`` up to the file path and source text.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from decimal import Decimal
from fractions import Fraction
from typing import Any

from encapverify.params import Params, SignalLaw, decimal_places


def decimal_text(x: Fraction | int | Decimal) -> str:
    """The exact decimal text of a rational with a terminating expansion."""
    f = Fraction(x)
    if f.denominator == 1:
        return f"{f.numerator}.0"
    places = decimal_places(f.denominator)
    if places is None:
        raise ValueError(f"{f} has no finite decimal expansion; round it before writing")
    scaled = f * 10**places
    assert scaled.denominator == 1
    s = str(abs(scaled.numerator)).rjust(places + 1, "0")
    text = s[:-places] + "." + s[-places:]
    return ("-" if f < 0 else "") + text


def round_inside(x: Fraction, places: int, direction: str) -> Fraction:
    """``x`` rounded to ``places`` decimals towards ``"down"`` or ``"up"`` (``places < 0``: to whole
    tens, hundreds, ...)."""
    scale = Fraction(10) ** places
    q = x * scale
    n = q.numerator // q.denominator
    if direction == "up" and n != q:
        n += 1
    return Fraction(n, scale)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (Fraction, Decimal)):
        return decimal_text(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _signal(s: SignalLaw) -> str:
    parts = [f'law = "{s.law}"', f"strength = {decimal_text(s.strength)}"]
    if s.scale is not None:
        parts.append(f"scale = {decimal_text(s.scale)}")
    if s.expr is not None:
        parts.append(f"expr = {_value(s.expr)}")
    return "{ " + ", ".join(parts) + " }"


def dumps(p: Params, *, header: str = "", extra: Mapping[str, Mapping[str, Any]] | None = None) -> str:
    """TOML text for ``p``; ``extra`` adds tables (e.g. ``{"counterexample": {...}}``)."""
    out: list[str] = []
    if header:
        out.extend("# " + line if line else "#" for line in header.splitlines())
    out.append(f"name = {_value(p.name)}")
    r = p.robot
    out += ["", "[robot]", f"radius = {decimal_text(r.radius)}"]
    if r.symmetric:
        out.append(f"sensors = {r.p}")
    else:
        out.append("sensor_angles_deg = " + _value(list(r.sensor_angles_deg)))
    out += [f"d_max = {decimal_text(r.d_max)}", f"r_safe = {decimal_text(r.r_safe)}",
            f"beta = {decimal_text(r.beta)}", f"signal = {_signal(r.signal)}"]
    out += ["", "[swarm]", f"count = {p.swarm.count}"]
    if p.swarm.initial is not None:
        out.append("initial = [" + ", ".join(_value(list(row)) for row in p.swarm.initial) + "]")
    e = p.environment
    out += ["", "[environment]", f'shape = "{e.shape}"']
    if e.shape == "rectangle":
        assert e.width is not None and e.height is not None
        out += [f"width = {decimal_text(e.width)}", f"height = {decimal_text(e.height)}"]
    elif e.shape == "disk":
        assert e.radius is not None
        out.append(f"radius = {decimal_text(e.radius)}")
    else:
        out.append("vertices = [" + ", ".join(_value(list(v)) for v in e.vertices) + "]")
    out += [f"r_safe = {decimal_text(e.r_safe)}", f"beta = {decimal_text(e.beta)}", f"signal = {_signal(e.signal)}"]
    for t in p.targets:
        out += ["", "[[targets]]", f"name = {_value(t.name)}", f"center = {_value(list(t.center))}",
                f"radius = {decimal_text(t.radius)}", f"r_safe = {decimal_text(t.r_safe)}",
                f"r_encap = {decimal_text(t.r_encap)}", f"beta = {decimal_text(t.beta)}",
                f"required = {t.required}", f"signal = {_signal(t.signal)}"]
    n = p.noise
    out += ["", "[noise]", f"level = {decimal_text(n.level)}", f'mode = "{n.mode}"',
            f"truncate = {decimal_text(n.truncate)}", f"truncate_static = {decimal_text(n.truncate_static)}",
            f"static_threshold_scale = {decimal_text(n.static_threshold_scale)}"]
    s = p.simulation
    out += ["", "[simulation]", f"steps = {s.steps}", f"episodes = {s.episodes}", f"seed = {s.seed}",
            f"update_period = {_value(list(s.update_period))}", f"start_offset = {_value(list(s.start_offset))}"]
    if p.controller.values:
        out += ["", "[controller]"] + [f"{k} = {_value(v)}" for k, v in p.controller.values]
    tables: dict[str, Mapping[str, Any]] = {}
    if p.counterexample is not None:
        tables["counterexample"] = dict(p.counterexample)
    if extra:
        tables.update(extra)
    for name, tab in tables.items():
        out += ["", f"[{name}]"] + [f"{k} = {_value(v)}" for k, v in tab.items()]
    return "\n".join(out) + "\n"


def _number_item(v: Fraction | int, integer: bool) -> Any:
    """A tomlkit item whose text is the exact decimal of ``v`` (never a rounded float)."""
    import tomlkit

    text = str(int(v)) if integer else decimal_text(v)
    return tomlkit.parse(f"x = {text}\n")["x"]


def edit(source: str, changes: Sequence[tuple[str, Fraction | int]], *, header: str = "") -> str:
    """``source`` (a parameter file's text) with only the dotted keys of ``changes`` set to their
    new values (``robot.d_max``, ``robot.sensors``, ``swarm.count``, ``environment.beta``,
    ``target_defaults.r_encap``, ``targets.<name>.required``), keeping every comment, key order
    and layout; ``header`` becomes comment lines at the top. Raises ``ValueError`` for a key
    whose place in the file cannot be determined (the caller then writes the whole file)."""
    import tomlkit
    from tomlkit.items import AoT, Table

    doc = tomlkit.parse(source)

    def table(name: str) -> Any:
        if name not in doc:
            doc[name] = tomlkit.table()
        t = doc[name]
        if not isinstance(t, Table | dict):
            raise ValueError(f"[{name}] is not a table in the file")
        return t

    for path, value in changes:
        parts = path.split(".")
        integer = parts[-1] in ("sensors", "count", "required")
        item = _number_item(value, integer)
        if parts[0] == "robot" and len(parts) == 2:
            robot = table("robot")
            if parts[1] == "sensors" and "sensor_angles_deg" in robot:
                del robot["sensor_angles_deg"]
            robot[parts[1]] = item
        elif parts == ["swarm", "count"]:
            swarm = table("swarm")
            swarm["count"] = item
            if "initial" in swarm:
                del swarm["initial"]  # a new count voids the listed initial states (as the search does)
        elif parts[0] == "environment" and len(parts) == 2:
            table("environment")[parts[1]] = item
        elif parts[0] in ("target_defaults", "targets"):
            targets = doc.get("targets")
            entries = list(targets) if isinstance(targets, AoT | list) else []
            if parts[0] == "target_defaults" and len(parts) == 2:
                table("target_defaults")[parts[1]] = item
                for t in entries:  # a target's own value would override the default
                    if parts[1] in t:
                        t[parts[1]] = _number_item(value, integer)
            elif len(parts) == 3:
                hit = [t for t in entries if t.get("name") == parts[1]]
                if len(hit) != 1:
                    raise ValueError(f"{path}: no single [[targets]] entry named {parts[1]!r} in the file")
                hit[0][parts[2]] = item
            else:
                raise ValueError(f"{path}: not a key this function can place")
        else:
            raise ValueError(f"{path}: not a key this function can place")
    text = tomlkit.dumps(doc)
    if header:
        text = "\n".join("# " + line if line else "#" for line in header.splitlines()) + "\n" + text
    return text
