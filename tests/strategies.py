"""Shared hypothesis strategies: parameter files as TOML text with exact decimals."""

from __future__ import annotations

from decimal import Decimal

from hypothesis import strategies as st


def decimals(lo: str, hi: str, places: int = 4) -> st.SearchStrategy[Decimal]:
    return st.decimals(min_value=Decimal(lo), max_value=Decimal(hi), places=places, allow_nan=False, allow_infinity=False)


@st.composite
def parameter_texts(draw: st.DrawFn) -> tuple[str, dict]:
    """A one-target parameter file in a large square, with its values; geometry always valid."""
    r_r = draw(decimals("0.1", "1.0", 3))
    symmetric = draw(st.booleans())
    if symmetric:
        p = draw(st.integers(min_value=2, max_value=64))
        sensors = f"sensors = {p}"
        half_gap = Decimal(180) / p
    else:
        n = draw(st.integers(min_value=3, max_value=9))
        angles = sorted(draw(st.lists(st.integers(min_value=0, max_value=359), min_size=n, max_size=n, unique=True)))
        sensors = "sensor_angles_deg = [" + ", ".join(str(a) for a in angles) + "]"
        gaps = [(angles[(i + 1) % n] - angles[i]) % 360 or 360 for i in range(n)]
        half_gap = Decimal(max(gaps)) / 2
    r_s = r_r * 2 + draw(decimals("0", "1.5", 3))
    d_max = draw(decimals("0.001", "0.6", 4))
    beta_r = draw(decimals("0.2", "3.0", 4))
    r_g = draw(decimals("0.1", "2.0", 3))
    r_gs = r_g + r_r + draw(decimals("0", "1.0", 3))
    r_encap = r_gs + draw(decimals("0.001", "3.0", 3))
    beta_g = draw(decimals("0.5", "12", 3))
    r_es = r_r + draw(decimals("0", "1.0", 3))
    beta_e = draw(decimals("0.2", "3.0", 3))
    n_g = draw(st.integers(min_value=1, max_value=14))
    text = f"""
[robot]
radius = {r_r}
{sensors}
d_max = {d_max}
r_safe = {r_s}
beta = {beta_r}
signal = {{ law = "inverse_square" }}

[swarm]
count = {n_g + 2}

[environment]
shape = "rectangle"
width = 60.0
height = 60.0
r_safe = {r_es}
beta = {beta_e}

[[targets]]
name = "t1"
center = [30.0, 30.0]
radius = {r_g}
r_safe = {r_gs}
r_encap = {r_encap}
beta = {beta_g}
required = {n_g}
"""
    values = dict(r_r=r_r, half_gap=half_gap, r_s=r_s, d_max=d_max, beta_r=beta_r, r_gs=r_gs,
                  r_encap=r_encap, beta_g=beta_g, r_es=r_es, beta_e=beta_e, n_g=n_g)
    return text, values
