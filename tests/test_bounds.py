"""Closed forms of the derived quantities agree with the checker and with mpmath."""

import mpmath
import pytest

from encapverify import params
from encapverify import quantities as bounds
from tests.conftest import EXAMPLES


@pytest.fixture(scope="module")
def ref() -> dict[str, bounds.Quantity]:
    return {q.key: q for q in bounds.quantities(params.load(EXAMPLES / "reference.toml"))}


def test_reference_closed_forms(ref) -> None:
    with mpmath.workdps(40):
        c = mpmath.cos(mpmath.pi / 8)
        sq = mpmath.sqrt(mpmath.mpf("1.94") - mpmath.mpf("1.3") * c)
        assert ref["d_max_bound"].decimal == pytest.approx(float((mpmath.mpf("1.3") + c / 2 - sq) / 2), rel=1e-14)
        assert ref["beta_r_max"].decimal == pytest.approx(float(mpmath.mpf("1.3") + c / 2), rel=1e-14)
        x = mpmath.mpf("0.07") + sq
        assert ref["I_safe.robot"].decimal == pytest.approx(float(1 / x**2 - 1 / mpmath.mpf("1.38") ** 2), rel=1e-12)
        assert ref["n0.t1"].decimal == pytest.approx(6.90814815, rel=1e-8)
    assert "sqrt(2)" in ref["beta_r_max"].closed_form  # cos(pi/8) in radicals
    assert ref["required_max.t1"].decimal == 6
    assert ref["r_encap_min.t1"].closed_form == "107/50"
    assert ref["p_min"].decimal == 3
    assert ref["I_safe.boundary"].decimal == pytest.approx(2.93534433, rel=1e-8)


def test_smallest_p_is_minimal() -> None:
    text = (EXAMPLES / "reference.toml").read_text().replace("d_max = 0.07", "d_max = 0.25")
    p = params.loads(text, "x.toml")
    pmin = bounds.smallest_p(p)
    assert pmin is not None and pmin > 3
    from dataclasses import replace
    from fractions import Fraction

    from encapverify.checker import check_params
    from encapverify.verdict import Verdict

    def deadlock_ok(k: int) -> bool:
        prm = replace(p, robot=replace(p.robot, sensor_angles_deg=tuple(Fraction(360 * i, k) for i in range(k)), symmetric=True))
        res = check_params(prm)
        return all(c.verdict == Verdict.HOLDS for c in res.checks if c.id.startswith(("deadlock.beta", "deadlock.d_max", "safety.influence")))

    assert deadlock_ok(pmin) and not deadlock_ok(pmin - 1)
