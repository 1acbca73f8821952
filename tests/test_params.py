"""The parameter model: exact values, and a clear message for every kind of bad input."""

import functools
from fractions import Fraction
from pathlib import Path

import pytest

from encapverify import params
from encapverify.errors import ParamError
from tests.conftest import EXAMPLES


def test_reference_values_are_exact() -> None:
    p = params.load(EXAMPLES / "reference.toml")
    assert p.robot.d_max == Fraction(7, 100)
    assert p.robot.beta == Fraction(138, 100)
    assert p.robot.p == 8 and p.robot.symmetric
    assert p.robot.half_max_gap_deg() == Fraction(45, 2)
    assert p.targets[0].r_encap == Fraction(214, 100)
    assert p.targets[0].required == 6
    assert p.environment.polygon()[2] == (Fraction(20), Fraction(20))
    assert p.simulation.steps == 3000 and p.noise.level == 0


def test_asymmetric_gaps() -> None:
    p = params.load(EXAMPLES / "asymmetric.toml")
    assert p.robot.gaps_deg() == (70, 80, 65, 75, 70)
    assert p.robot.half_max_gap_deg() == 40
    assert not p.robot.symmetric


def test_target_defaults_and_overrides() -> None:
    p = params.load(EXAMPLES / "three-targets.toml")
    assert [t.name for t in p.targets] == ["t1", "t2", "t3"]
    assert [t.required for t in p.targets] == [6, 4, 7]
    assert p.targets[2].r_encap == Fraction(5, 2)
    assert p.targets[1].r_encap == Fraction(214, 100)


def _mutate(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


# (old, new, fragments expected in the message, line expected or None)
BAD = [
    ("d_max = 0.07", "d_max = -0.07", ["robot.d_max", "is -0.07", "> 0"], 8),
    ("d_max = 0.07", "d_max = nan", ["robot.d_max", "finite"], 8),
    ("d_max = 0.07", "d_max = inf", ["robot.d_max", "finite"], 8),
    ("d_max = 0.07", "d_max = \"0.07\"", ["robot.d_max", "must be a number", "string"], 8),
    ("d_max = 0.07", "d_max = true", ["robot.d_max", "must be a number", "true"], 8),
    ("d_max = 0.07", "dmax = 0.07", ["robot.dmax", "unknown key 'dmax'", "did you mean 'd_max'"], 8),
    ("sensors = 8", "sensors = 8.0", ["robot.sensors", "whole number"], 7),
    ("sensors = 8", "sensors = 0", ["robot.sensors", "between 1 and 3600"], 7),
    ("sensors = 8", "sensors = 8\nsensor_angles_deg = [0, 90, 180]", ["robot.sensor_angles_deg", "not both"], None),
    ("sensors = 8", "sensor_angles_deg = [0, 180, 90]", ["robot.sensor_angles_deg", "increase strictly"], 7),
    ("sensors = 8", "sensor_angles_deg = [0, 360]", ["robot.sensor_angles_deg[1]", "< 360"], 7),
    ("sensors = 8", "", ["robot", "missing 'sensors'"], None),
    ("shape = \"rectangle\"", "shape = \"rectangel\"", ["environment.shape", "did you mean \"rectangle\""], None),
    ("width = 20.0", "radius = 20.0", ["environment.radius", "does not apply to shape \"rectangle\""], None),
    ("count = 10", "count = 10\ninitial = [[1.0, 2.0, 0.0]]", ["swarm.initial", "1 entries", "swarm.count is 10"], None),
    ("count = 10", "count = 2\ninitial = [[1.0, 2.0], [3.0, 4.0, 0.0]]", ["swarm.initial[0]", "3 numbers"], None),
    ("law = \"inverse_square\", strength = 1.0", "law = \"quadratic\"", ["robot.signal.law", "valid values"], 11),
    ("law = \"inverse_square\", strength = 1.0", "law = \"inverse_square\", scale = 2.0", ["robot.signal.scale", "does not apply"], 11),
    ("law = \"inverse_square\", strength = 1.0", "law = \"exponential\"", ["robot.signal", "missing required key 'scale'"], 11),
    ("law = \"inverse_square\", strength = 1.0", "law = \"exponential\", scale = 0", ["robot.signal.scale", "non-zero"], 11),
    ("required = 6", "required = 0", ["target_defaults.required", "between 1 and"], None),
    ("center = [10.0, 10.0]", "center = [10.0]", ["targets[0].center", "2 numbers"], None),
    ("center = [10.0, 10.0]", "centre = [10.0, 10.0]", ["targets[0].centre", "did you mean 'center'"], None),
    ("mode = \"per_sensor\"", "mode = \"per_sensr\"", ["noise.mode", "did you mean \"per_sensor\""], None),
    ("truncate = 1.0", "truncate = 1.5", ["noise.truncate", "<= 1"], None),
    ("steps = 3000", "steps = 0", ["simulation.steps", "between 1"], None),
    ("update_period = [1]", "update_period = []", ["simulation.update_period", "at least 1"], None),
    ("[noise]", "[nosie]", ["nosie", "did you mean 'noise'"], None),
]


@pytest.mark.parametrize("old,new,fragments,line", BAD, ids=[b[1][:40] for b in BAD])
def test_bad_input_messages(reference_text: str, old: str, new: str, fragments: list[str], line: int | None) -> None:
    text = _mutate(reference_text, old, new)
    with pytest.raises(ParamError) as info:
        params.loads(text, "bad.toml")
    msg = str(info.value)
    assert msg.startswith("bad.toml")
    for f in fragments:
        assert f in msg, (f, msg)
    if line is not None:
        assert info.value.line is not None
        assert info.value.line == line, msg
        last = info.value.key.split(".")[-1].split("[")[0]
        assert last in text.splitlines()[line - 1], msg


def test_toml_syntax_error_names_line(reference_text: str) -> None:
    text = _mutate(reference_text, "d_max = 0.07", "d_max = = 0.07")
    with pytest.raises(ParamError) as info:
        params.loads(text, "syn.toml")
    assert "TOML syntax error" in str(info.value)
    assert info.value.line == 8


def test_missing_tables(reference_text: str) -> None:
    with pytest.raises(ParamError, match="missing required key 'robot'"):
        params.loads("name = 'x'\n", "m.toml")
    text = reference_text.split("[[targets]]")[0]
    with pytest.raises(ParamError, match=r"targets: missing; add at least one \[\[targets\]\]"):
        params.loads(text, "m.toml")


def test_missing_target_key_without_defaults(reference_text: str) -> None:
    text = _mutate(reference_text, "r_encap = 2.14", "")
    with pytest.raises(ParamError, match=r"targets\[0\]: missing 'r_encap'.*\[target_defaults\]"):
        params.loads(text, "m.toml")


def test_duplicate_target_names(reference_text: str) -> None:
    text = reference_text + '\n[[targets]]\nname = "t1"\ncenter = [3.0, 3.0]\n'
    with pytest.raises(ParamError, match=r"targets\[1\].name.*unique"):
        params.loads(text, "d.toml")


def test_missing_file_and_directory(tmp_path) -> None:
    with pytest.raises(ParamError, match="no such file"):
        params.load(tmp_path / "nope.toml")
    with pytest.raises(ParamError, match="is a directory"):
        params.load(tmp_path)
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ParamError, match="not UTF-8"):
        params.load(tmp_path / "bin.toml")


def test_fmt() -> None:
    assert params.fmt(Fraction(7, 100)) == "0.07"
    assert params.fmt(Fraction(1, 3)) == "1/3"
    assert params.fmt(Fraction(5)) == "5"


# --------------------------------------------------------------------------------------
# Hostile inputs: a refusal (exit 2) naming what is wrong, quickly, for every command that reads a file

_REF = (Path(__file__).resolve().parent.parent / "examples" / "reference.toml").read_text()


def _swap(old: str, new: str) -> str:
    assert old in _REF, old
    return _REF.replace(old, new, 1)


HOSTILE = [
    ("beta-1e308", lambda: _swap("beta = 1.38", "beta = 1e308"), "between 1e-12 and 1e12"),
    ("width-1e308", lambda: _swap("width = 20.0", "width = 1e308"), "between 1e-12 and 1e12"),
    ("width-huge-exponent", lambda: _swap("width = 20.0", "width = 1e100000000"), "exponent out of range"),
    ("d_max-tiny-exponent", lambda: _swap("d_max = 0.07", "d_max = 1e-100000000"), "exponent out of range"),
    ("d_max-10000-digits", lambda: _swap("d_max = 0.07", "d_max = 0." + "7" * 10000), "at most 1000 significant digits"),
    ("count-5000-digits", lambda: _swap("count = 10", "count = " + "9" * 5000), "an integer of 5000 digits"),
    ("count-1e13", lambda: _swap("count = 10", "count = 10000000000000"), "between 1 and 1000000"),
    ("initial-nested-5000", lambda: _swap("[swarm]\n", "[swarm]\ninitial = " + "[" * 5000 + "]" * 5000 + "\n"), "nests"),
    ("inline-table-nested-3000", lambda: _REF + "\nx = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n", "nests"),
    ("dotted-key-20000", lambda: _REF + "\n" + ".".join(["a"] * 20000) + " = 1\n", "nests"),
    ("initial-1e308", lambda: _swap("[swarm]\n", "[swarm]\ninitial = [[1e308, 1e308, 0.0]]\n"), "between 1e-12 and 1e12"),
]


@pytest.mark.parametrize(("name", "make", "needle"), HOSTILE, ids=[h[0] for h in HOSTILE])
@pytest.mark.parametrize("command", ["check", "bounds", "simulate", "report", "falsify", "synth", "replay", "experiment"])
def test_hostile_input_is_refused_quickly(tmp_path: Path, name: str, make: object, needle: str, command: str) -> None:
    import io
    import time

    from encapverify.cli import main

    f = tmp_path / f"{name}.toml"
    f.write_text(make())  # type: ignore[operator]
    extra = {"check": [], "bounds": [], "simulate": ["--episodes", "1", "--steps", "1"],
             "report": ["-o", str(tmp_path / "r.md")], "falsify": ["--examples", "1", "--out", str(tmp_path / "cx")],
             "synth": ["--free", "robot.d_max", "--maximize", "robot.d_max"], "replay": [],
             "experiment": ["--runs", "1", "--steps", "1", "--out", str(tmp_path / "x")]}[command]
    argv = ["experiment", "sensors", str(f), *extra] if command == "experiment" else [command, str(f), *extra]
    out, err = io.StringIO(), io.StringIO()
    t0 = time.perf_counter()
    code = main(argv, out, err)
    took = time.perf_counter() - t0
    text = " ".join((out.getvalue() + err.getvalue()).split())  # the text format wraps long lines
    assert code == 2, text[-500:]
    assert needle in text and f.name in text and "internal error" not in text
    assert took < 10, f"{took:.1f} s"


def test_special_files_are_refused(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    with pytest.raises(params.ParamError, match="not a regular file"):
        params.load(fifo)
    if Path("/dev/zero").exists():
        with pytest.raises(params.ParamError, match="not a regular file"):
            params.load("/dev/zero")
    big = tmp_path / "big.toml"
    big.write_text(_REF + "#" * (params.MAX_FILE_BYTES + 1))
    with pytest.raises(params.ParamError, match="larger than 1,000,000 bytes"):
        params.load(big)


def test_key_lines_follow_tables_arrays_of_tables_dotted_and_quoted_keys() -> None:
    text = "\n".join([
        'name = "x"',                 # 1
        "[robot]",                    # 2
        "radius = 0.5",               # 3
        'signal = { law = "linear" }',  # 4
        "[swarm]",                    # 5
        "initial = [",                # 6
        "  [1.0, 2.0, 0.0],",         # 7
        "]",                          # 8
        'note = """',                 # 9
        "fake = 1",                   # 10: inside a string, not a key
        '"""',                        # 11
        "[[targets]]",                # 12
        "name = 'a'",                 # 13
        "[[targets]]",                # 14
        "center = [1.0, 2.0]",        # 15
        "[targets.signal]",           # 16
        'law = "linear"',             # 17
        "'quoted'.deep = 1",          # 18: in [targets.signal] of the second target
    ]) + "\n"
    line = functools.partial(params.key_line, text)
    assert (line("name"), line("robot.radius"), line("robot.signal.law"), line("swarm.initial")) == (1, 3, 4, 6)
    assert line("swarm.initial[0]") == 7 and line("swarm.initial[0][2]") == 7 and line("swarm.initial[1]") == 6
    assert line("swarm.fake") == 5
    assert (line("targets[0]"), line("targets[0].name"), line("targets[1].center"), line("targets[1].signal.law")) == (12, 13, 15, 17)
    assert line("targets[1].signal.quoted.deep") == 18 and line("nothing") is None


def test_each_element_of_a_multi_line_array_gets_its_own_line() -> None:
    text = "\n".join([
        "[swarm]",                              # 1
        "initial = [ [0, 1,",                   # 2: element 0 starts here
        '  2], # a comment, with [brackets]',   # 3
        "  [3, \"4,]\",",                       # 4: a string holding a comma and a bracket
        "   5],",                               # 5
        "  [",                                  # 6: element 2
        "    6, 7,",                            # 7
        "    8",                                # 8
        "  ],",                                 # 9
        "  ]",                                  # 10
        "[environment]",                        # 11
        "vertices = [{x = [1,",                 # 12: inline tables are not indexed inside
        "  2]}, [3]]",                          # 13
        '"r\u00e4dius" = 1',                   # 14
        '"h\u00f6he" = [1,',                   # 15
        "  2]",                                 # 16
    ]) + "\n"
    line = functools.partial(params.key_line, text)
    assert [line(f"swarm.initial[{k}]") for k in range(3)] == [2, 4, 6]
    assert [line(f"swarm.initial[0][{k}]") for k in range(3)] == [2, 2, 3]
    assert [line(f"swarm.initial[1][{k}]") for k in range(3)] == [4, 4, 5]
    assert [line(f"swarm.initial[2][{k}]") for k in range(3)] == [7, 7, 8]
    assert line("swarm.initial[3]") == 2
    assert (line("environment.vertices[0]"), line("environment.vertices[0].x[1]"), line("environment.vertices[1]")) == (12, 12, 13)
    assert line("environment.r\u00e4dius") == 14 and line("environment.h\u00f6he[1]") == 16


def test_a_bad_element_and_a_quoted_key_are_reported_on_their_own_line() -> None:
    base = (EXAMPLES / "corrected.toml").read_text()
    spread = base.replace("update_period = [1]", "update_period = [\n  1,\n  \"x\",\n]")
    with pytest.raises(ParamError) as info:
        params.loads(spread, "f.toml")
    at = spread.index('"x"')
    assert (info.value.key, info.value.line) == ("simulation.update_period[1]", spread.count("\n", 0, at) + 1)
    quoted = base.replace("radius = 0.5", '"r\u00e4dius" = 0.5', 1)
    with pytest.raises(ParamError) as info:
        params.loads(quoted, "f.toml")
    at = quoted.index("r\u00e4dius")
    assert (info.value.key, info.value.line) == ("robot.r\u00e4dius", quoted.count("\n", 0, at) + 1)


def test_unknown_keys_anywhere_get_their_line(tmp_path: Path) -> None:
    base = (EXAMPLES / "reference.toml").read_text()
    for text, key, at in [(base + "\n[robot.extra]\na = 1\n", "robot.extra", base.count("\n") + 2),
                          (base + "\nfoo.bar = 1\n", "simulation.foo", base.count("\n") + 2),
                          ("foo.bar = 1\n" + base, "foo", 1)]:
        with pytest.raises(ParamError) as info:
            params.loads(text, "f.toml")
        assert (info.value.key, info.value.line) == (key, at)


@pytest.mark.parametrize(("text", "line", "key", "said"), [
    ("[robot]\nradius = 0.5\nsensors = 8\nd_max = 1e300\n", 4, "robot.d_max", "1e300 is out of range"),
    ("[robot]\nradius = 0.5\nradius = 0.6\n", 3, "robot.radius", "Cannot overwrite a value"),
    ("[robot]\nradius = " + "9" * 4400 + "\n", 2, "robot.radius", "an integer of 4400 digits"),
    ("[[targets]]\nname = 't1'\nr_safe = 1e-300\n", 3, "targets.r_safe", "out of range"),
])
def test_a_value_the_toml_reader_refuses_is_named_by_line_and_key(text: str, line: int, key: str, said: str) -> None:
    """A number out of range, a duplicate key and an integer beyond Python's digit limit are
    refused while the TOML is read, before any key is known; the message still names the line and
    the key written there (the last gave neither, and a truncated Python message, before)."""
    with pytest.raises(params.ParamError) as info:
        params.loads(text, "f.toml")
    e = info.value
    assert (e.line, e.key) == (line, key) and said in str(e), str(e)
    assert str(e).startswith(f"f.toml:{line}: {key}: ")


@pytest.mark.parametrize(("written", "shown"), [
    ("3e3", "written without a decimal point, got 3e3"), ("2.5E+2", "written without a decimal point, got 2.5e2"),
    ("1.5e-7", "must be a whole number, got 1.5e-7"), ("nan", "got nan"), ("-inf", "got -inf"), ("+inf", "got inf"),
])
def test_a_number_is_quoted_as_toml_spells_it(written: str, shown: str) -> None:
    base = (EXAMPLES / "reference.toml").read_text()
    with pytest.raises(ParamError) as info:
        params.loads(base.replace("steps = 3000", f"steps = {written}"), "f.toml")
    assert info.value.key == "simulation.steps" and info.value.detail.endswith(shown), info.value.detail


@pytest.mark.parametrize(("change", "key"), [
    (('name = "corrected"', 'name = """abc\\"""def"""'), "robot.d_max"),    # an escaped quote in a multi-line string
    (('name = "corrected"', 'name = """ab\ncd""""'), "robot.d_max"),        # a closing run of four quotes
    (("# r_r", "# r_r \u2028 \u0085 \u2029"), "robot.d_max"),               # characters TOML reads as ordinary
    (("radius = 0.5 ", '"ra.dius" = 0.5 '), "robot.ra.dius"),               # quoted keys holding . [ ] or escapes
    (("radius = 0.5 ", '"ra[1]" = 0.5 '), "robot.ra[1]"),
    (("radius = 0.5 ", '"ra\\"d" = 0.5 '), 'robot.ra"d'),
    (("radius = 0.5 ", '"\\u0041b" = 0.5 '), "robot.Ab"),
])
def test_strings_and_quoted_keys_do_not_shift_the_reported_line(change: tuple[str, str], key: str) -> None:
    base = (EXAMPLES / "corrected.toml").read_text()
    assert change[0] in base
    text = base.replace(*change, 1)
    if key == "robot.d_max":
        text = text.replace("d_max = 0.07", "d_max = -0.07", 1)
    want = next(k for k, line in enumerate(text.split("\n"), 1)
                if line.startswith("d_max" if key == "robot.d_max" else change[1].split(" =")[0]))
    for body in (text, text.replace("\n", "\r\n")):
        with pytest.raises(ParamError) as info:
            params.loads(body, "f.toml")
        assert (info.value.key, info.value.line) == (key, want), info.value


@pytest.mark.parametrize("name", ["", ".", "..", ".hidden", "a/b", "a\\\\b", "tab\\there", "del\\u007fx", "nel\\u0085x",
                                  "csi\\u009bx"])
def test_a_name_that_would_make_a_hidden_or_misplaced_file_is_refused(name: str) -> None:
    """``name`` names falsify's counterexample files (``NAME.LEMMA.SHARD.toml``): an empty one or one
    starting with '.' would write hidden files, a '/' or '\\\\' another directory's; a control character (C0, DEL
    or C1: U+0085 is a line break, U+009B a terminal's escape) would go into a file name."""
    text = (EXAMPLES / "corrected.toml").read_text().replace('name = "corrected"', f'name = "{name}"')
    with pytest.raises(ParamError) as exc:
        params.loads(text, "n.toml")
    assert exc.value.key == "name" and exc.value.line == 3 and "does not start with '.'" in str(exc.value)
    assert params.loads(text.replace(f'name = "{name}"', 'name = "a name-1.b"'), "n.toml").name == "a name-1.b"


def test_a_name_from_a_hidden_files_stem_drops_its_dots() -> None:
    text = (EXAMPLES / "corrected.toml").read_text().replace('name = "corrected"\n', "")
    assert params.loads(text, "/tmp/.hid.toml").name == "hid"
    assert params.loads(text, "/tmp/..toml").name == "params"
    assert params.loads(text, "/tmp/plain.toml").name == "plain"


def test_a_byte_order_mark_is_named_as_the_problem(tmp_path: Path) -> None:
    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + (EXAMPLES / "corrected.toml").read_bytes())
    with pytest.raises(ParamError, match="starts with a byte-order mark") as exc:
        params.load(f)
    assert exc.value.line == 1 and str(f) in str(exc.value)
