"""LaTeX math, as sympy and the derivations print it, translated to Typst math.

The derivation steps and derived quantities carry LaTeX (``sympy.latex`` output plus a few
hand-written formulas). Markdown shows that LaTeX as it is; the PDF needs Typst math, which
this small translator produces: a tokenizer, a recursive reader of groups, scripts and
commands, and a table of symbols. It covers the LaTeX subset sympy emits (fractions, roots,
``\\left``/``\\right`` delimiters, function names, ``\\operatorname``, ``\\text``, Greek letters,
relations and logic symbols) and raises :class:`UnsupportedLatex` on anything else, so that a
report never shows mistranslated mathematics.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["UnsupportedLatex", "break_points", "split_math", "to_typst", "text_of", "typst_string"]


class UnsupportedLatex(ValueError):
    """A LaTeX construct outside the subset this translator knows."""


GREEK = {
    name: name
    for name in (
        "alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi pi rho sigma tau "
        "upsilon phi chi psi omega Gamma Delta Theta Lambda Xi Pi Sigma Upsilon Phi Psi Omega"
    ).split()
}
GREEK.update({"varepsilon": "epsilon.alt", "vartheta": "theta.alt", "varphi": "phi", "varpi": "pi.alt",
              "varrho": "rho.alt", "varsigma": "sigma.alt"})
GREEK["phi"] = "phi.alt"  # LaTeX \phi is the straight form; Typst's phi is the curly one

SYMBOLS = {
    "geq": "≥", "ge": "≥", "leq": "≤", "le": "≤", "neq": "≠", "ne": "≠", "lt": "<", "gt": ">",
    "Rightarrow": "⇒", "implies": "⇒", "Leftarrow": "⇐", "Leftrightarrow": "⇔", "iff": "⇔",
    "rightarrow": "→", "to": "→", "leftarrow": "←", "mapsto": "↦", "nearrow": "↗", "searrow": "↘",
    "wedge": "∧", "land": "∧", "vee": "∨", "lor": "∨", "neg": "¬", "lnot": "¬",
    "in": "∈", "notin": "∉", "subset": "⊂", "subseteq": "⊆", "cup": "∪", "cap": "∩",
    "setminus": "∖", "forall": "∀", "exists": "∃", "equiv": "≡", "approx": "≈", "sim": "∼",
    "varnothing": "∅", "emptyset": "∅", "cdot": "⋅", "times": "×", "pm": "±", "mp": "∓",
    "infty": "∞", "partial": "∂", "circ": "∘", "ldots": "…", "dots": "…", "cdots": "⋯",
    "prime": "′", "mid": "|", "vert": "|", "lVert": "‖", "rVert": "‖", "Vert": "‖", "|": "‖",
    "langle": "⟨", "rangle": "⟩", "lfloor": "⌊", "rfloor": "⌋", "lceil": "⌈", "rceil": "⌉",
    "sum": "∑", "prod": "∏", "int": "∫", "iint": "∬", "oint": "∮", "deg": "°",
}

FUNCTIONS = {
    "sin": "sin", "cos": "cos", "tan": "tan", "cot": "cot", "sec": "sec", "csc": "csc",
    "arcsin": "arcsin", "arccos": "arccos", "arctan": "arctan", "asin": "arcsin", "acos": "arccos",
    "atan": "arctan", "sinh": "sinh", "cosh": "cosh", "tanh": "tanh", "log": "log", "ln": "ln",
    "exp": "exp", "max": "max", "min": "min", "sup": "sup", "inf": "inf", "lim": "lim",
    "det": "det", "gcd": "gcd", "arg": "arg",
}

SPACES = {";": "thick", ",": "thin", ":": "med", " ": "med", "!": "", "quad": "quad", "qquad": "wide"}

DELIMS = {"(": "(", ")": ")", "[": "[", "]": "]", "\\{": "{", "\\}": "}", "|": "|", ".": "",
          "\\|": "‖", "\\lVert": "‖", "\\rVert": "‖", "\\vert": "|", "\\langle": "⟨", "\\rangle": "⟩"}

TEXT_ESCAPES = {"\\_": "_", "\\&": "&", "\\%": "%", "\\#": "#", "\\$": "$", "\\{": "{", "\\}": "}",
                "\\^{}": "^", "\\~{}": "~", "\\textbackslash{}": "\\", "\\ ": " "}

_TOKEN = re.compile(r"\\[a-zA-Z]+|\\.|\d+(?:\.\d+)?|[a-zA-Z]|\s+|.", re.S)


def typst_string(s: str) -> str:
    """``s`` as a Typst string literal (upright text inside math)."""
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def split_math(text: str) -> list[tuple[bool, str]]:
    """Split prose with ``$...$`` inline math into ``(is_math, piece)`` parts; ``\\$`` in prose is a
    literal dollar sign."""
    parts: list[tuple[bool, str]] = []
    for i, piece in enumerate(re.split(r"(?<!\\)\$", text)):
        if piece:
            parts.append((i % 2 == 1, piece if i % 2 else piece.replace("\\$", "$")))
    return parts


def text_of(latex: str) -> str | None:
    """The plain text of a formula that is only ``\\text{...}``, else ``None``."""
    m = re.fullmatch(r"\s*\\text\{(.*)\}\s*", latex, re.S)
    if m is None or _brace_depth_ok(m.group(1)) is False:
        return None
    return _unescape_text(m.group(1))


def _brace_depth_ok(s: str) -> bool:
    depth = 0
    i = 0
    while i < len(s):
        if s[i] == "\\":
            i += 2
            continue
        if s[i] == "{":
            depth += 1
        elif s[i] == "}":
            depth -= 1
            if depth < 0:
                return False
        i += 1
    return depth == 0


def _unescape_text(s: str) -> str:
    out = s
    for k in sorted(TEXT_ESCAPES, key=len, reverse=True):
        out = out.replace(k, TEXT_ESCAPES[k])
    return out


@dataclass
class _Reader:
    tokens: list[str]
    pos: int = 0

    def peek(self, skip_space: bool = True) -> str | None:
        i = self.pos
        while skip_space and i < len(self.tokens) and self.tokens[i].isspace():
            i += 1
        return self.tokens[i] if i < len(self.tokens) else None

    def next(self, skip_space: bool = True) -> str:
        while skip_space and self.pos < len(self.tokens) and self.tokens[self.pos].isspace():
            self.pos += 1
        if self.pos >= len(self.tokens):
            raise UnsupportedLatex("unexpected end of formula")
        tok = self.tokens[self.pos]
        self.pos += 1
        return tok

    def raw_group(self) -> str:
        """The source text of the next ``{...}`` group, unparsed (for ``\\text``)."""
        if self.next() != "{":
            raise UnsupportedLatex("expected '{'")
        depth, parts = 1, list[str]()
        while True:
            tok = self.next(skip_space=False)
            if tok == "{":
                depth += 1
            elif tok == "}":
                depth -= 1
                if depth == 0:
                    return "".join(parts)
            parts.append(tok)


def to_typst(latex: str) -> str:
    """Typst math for a LaTeX formula (no surrounding dollars). Raises :class:`UnsupportedLatex`."""
    reader = _Reader([t for t in _TOKEN.findall(latex)])
    atoms = _sequence(reader, stop=())
    if reader.peek() is not None:
        raise UnsupportedLatex(f"unbalanced '{reader.peek()}' in {latex!r}")
    return _join(atoms)


def _join(atoms: list[str]) -> str:
    return " ".join(a for a in atoms if a != "")


def _sequence(r: _Reader, stop: tuple[str, ...]) -> list[str]:
    atoms: list[str] = []
    while True:
        tok = r.peek()
        if tok is None or tok in stop:
            return atoms
        if tok in ("^", "_"):
            r.next()
            base = atoms.pop() if atoms else '""'
            script = _script(r)
            atoms.append(base + "°" if tok == "^" and script in ("∘", "(∘)") else base + tok + script)
            continue
        atom = _atom(r)
        if atom:
            atoms.append(atom)


def _script(r: _Reader) -> str:
    """A sub- or superscript argument: a single token bare, several in parentheses."""
    src = _group_or_atom(r)
    if re.fullmatch(r"[a-zA-Z]|\d+", src):
        return src
    if re.fullmatch(r"(?:[a-zA-Z] )+[a-zA-Z]", src):  # d_{max}: a word, set upright
        return typst_string(src.replace(" ", ""))
    return f"({src})"


def _expect(r: _Reader, tok: str) -> None:
    got = r.next()
    if got != tok:
        raise UnsupportedLatex(f"expected {tok!r}, got {got!r}")


def _argument(r: _Reader) -> str:
    """A command argument: a ``{...}`` group or a single token; commas escaped for Typst calls."""
    return _escape_top_commas(_group_or_atom(r))


def _group_or_atom(r: _Reader) -> str:
    """A ``{...}`` group or a single token, translated."""
    if r.peek() == "{":
        r.next()
        inner = _sequence(r, stop=("}",))
        _expect(r, "}")
        return _join(inner)
    return _atom(r)


def _escape_top_commas(src: str) -> str:
    out: list[str] = []
    depth, in_str = 0, False
    i = 0
    while i < len(src):
        ch = src[i]
        if in_str:
            out.append(ch)
            if ch == "\\" and i + 1 < len(src):
                out.append(src[i + 1])
                i += 1
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
            out.append(ch)
        elif ch in "([{":
            depth += 1
            out.append(ch)
        elif ch in ")]}":
            depth -= 1
            out.append(ch)
        elif ch in ",;" and depth <= 0:
            out.append("\\" + ch)
        else:
            out.append(ch)
        i += 1
    return "".join(out)


def _atom(r: _Reader) -> str:
    tok = r.next()
    if tok == "{":
        inner = _sequence(r, stop=("}",))
        _expect(r, "}")
        body = _join(inner)
        # a braced group that will take a script must stay one unit
        return f"({body})" if r.peek() in ("^", "_") and len(inner) > 1 else body
    if tok == "}":
        raise UnsupportedLatex("unbalanced '}'")
    if re.fullmatch(r"\d+(?:\.\d+)?|[a-zA-Z]", tok):
        return tok
    if tok.startswith("\\"):
        return _command(r, tok)
    if tok in "+-=<>(),[]|!'/.:*":
        # a LaTeX slash is a slash: Typst would make a bare "/" a fraction
        return {"*": "∗", ",": ",", ":": ":", "/": "\\/"}.get(tok, tok) if tok not in "[]" else tok
    if tok in "&;#$\"\\~@`":
        raise UnsupportedLatex(f"character {tok!r}")
    if ord(tok) > 127:
        return tok
    raise UnsupportedLatex(f"character {tok!r}")


def _command(r: _Reader, tok: str) -> str:
    name = tok[1:]
    if name in SPACES:
        return SPACES[name]
    if name == "lVert":
        inner = _sequence(r, stop=("\\rVert",))
        _expect(r, "\\rVert")
        return f"norm({_escape_top_commas(_join(inner))})"
    if name in GREEK:
        return GREEK[name]
    if name in SYMBOLS:
        return SYMBOLS[name]
    if name in ("{", "}"):
        return "\\" + name
    if name == "_":
        return '"_"'
    if name in FUNCTIONS:
        return FUNCTIONS[name]
    if name in ("frac", "dfrac", "tfrac"):
        num = _argument(r)
        den = _argument(r)
        return f"frac({num}, {den})"
    if name == "sqrt":
        if r.peek() == "[":
            r.next()
            idx = _sequence(r, stop=("]",))
            _expect(r, "]")
            return f"root({_escape_top_commas(_join(idx))}, {_argument(r)})"
        return f"sqrt({_argument(r)})"
    if name == "operatorname":
        word = _unescape_text(r.raw_group()).strip()
        return FUNCTIONS.get(word, f"op({typst_string(word)})")
    if name in ("text", "mathrm", "textrm", "mbox"):
        return typst_string(_unescape_text(r.raw_group()))
    if name in ("overline", "bar"):
        return f"overline({_argument(r)})"
    if name == "underline":
        return f"underline({_argument(r)})"
    if name in ("mathbf", "boldsymbol"):
        return f"bold({_argument(r)})"
    if name == "mathit":
        return f"italic({_argument(r)})"
    if name in ("left", "right", "bigl", "bigr", "Bigl", "Bigr", "big", "Big"):
        d = r.next()
        if d == "\\" or d not in DELIMS:
            raise UnsupportedLatex(f"delimiter {d!r}")
        return DELIMS[d]
    if name == "pmod":
        return f"quad (mod {_argument(r)})"
    if name == "bmod":
        return "mod"
    if name in ("displaystyle", "limits", "nolimits"):
        return ""
    raise UnsupportedLatex(f"command {tok}")


GROUP_OPS = ("⇒", "⇔", "=", "≤", "≥", "<", ">", "≡", "∈", "≠", "→", "quad", "wide")
"""Top-level operators a long formula may be cut before: implications, relations, wide spaces."""
TERM_OPS = ("+", "-", "±", "∓", "∧", "∨")
"""Top-level operators a group too long for one line may be cut before: sums and conjunctions."""
SPACE_OPS = ("quad", "wide")
"""Group separators that are only space: dropped where a line starts with them."""


def _pieces(tokens: list[str], ops: tuple[str, ...]) -> list[tuple[str, list[str]]]:
    """``tokens`` cut before each top-level (unbracketed, unquoted) operator of ``ops``: (operator,
    tokens) pairs. An operator with nothing before it in its piece is unary and stays in the piece."""
    pieces: list[tuple[str, list[str]]] = [("", [])]
    depth, in_str = 0, False
    for tok in tokens:
        if not in_str and depth == 0 and tok in ops and (pieces[-1][0] or pieces[-1][1]):
            pieces.append((tok, []))
            continue
        pieces[-1][1].append(tok)
        for i, ch in enumerate(tok):
            if ch == '"' and (i == 0 or tok[i - 1] != "\\"):
                in_str = not in_str
            elif not in_str and ch in "([{" and (i == 0 or tok[i - 1] != "\\"):
                depth += 1
            elif not in_str and ch in ")]}" and (i == 0 or tok[i - 1] != "\\"):
                depth -= 1
    return pieces


def break_points(typ: str) -> list[tuple[str, list[str]]]:
    """Where a long Typst formula may be cut: ``(operator, terms)`` groups, one before each top-level
    implication, relation or wide space (:data:`GROUP_OPS`); each group's terms cut before its
    top-level sums and conjunctions (:data:`TERM_OPS`), every term but the first starting with its
    operator. Nothing inside brackets, a fraction, a root or a string is ever cut, and the pieces
    joined with spaces give ``typ`` back.
    """
    out: list[tuple[str, list[str]]] = []
    for op, toks in _pieces(typ.split(" "), GROUP_OPS):
        terms = [" ".join(([top] if top else []) + t) for top, t in _pieces(toks, TERM_OPS)]
        out.append((op, [t for t in terms if t]))
    return out
