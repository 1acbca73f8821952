# This file is produced from encapverify/derivations.py; do not edit it by hand.
# Regenerate: python -m encapverify.derivations --write
# CI compares it with a fresh rendering (tests/test_derivations.py).
"""Formulas the checker evaluates, each the result of a verified derivation. Eqs. 10, 15-18.

Trees: ("sym", name), ("rat", num, den), ("add", t, ...), ("mul", t, ...),
("pow", t, k) with integer k, ("sqrt", t), ("acos", t), ("pi",).
Symbols: r_r, r_s, c, d_max, beta_r, R.
SOURCE_DIGEST is the sha256 of encapverify.derivations.canonical_text(FORMULAS).
"""

SOURCE_DIGEST = "e95bf3720a35471e4c8384c329ca3d8984ab833054111fe97581f89232164782"

FORMULAS: dict[str, tuple] = {
    # Eq. 10: d_k at d_s = r_s
    # sensor_distance = sqrt(-2*c*r_r*r_s + r_r**2 + r_s**2)
    "sensor_distance": ("sqrt",
        ("add",
            ("mul", ("rat", -2, 1), ("sym", "c"), ("sym", "r_r"), ("sym", "r_s")),
            ("pow", ("sym", "r_r"), 2),
            ("pow", ("sym", "r_s"), 2),
        ),
    ),
    # Eq. 10: argument of B_s in I_s^safe
    # threshold_distance = d_max + sqrt(-2*c*r_r*r_s + r_r**2 + r_s**2)
    "threshold_distance": ("add",
        ("sqrt",
            ("add",
                ("mul", ("rat", -2, 1), ("sym", "c"), ("sym", "r_r"), ("sym", "r_s")),
                ("pow", ("sym", "r_r"), 2),
                ("pow", ("sym", "r_s"), 2),
            ),
        ),
        ("sym", "d_max"),
    ),
    # Lemma V.3 (2), Eq. 16: B_r^-1(I_r^safe) + d_max, r_s = r_r^safe
    # beta_r_lower = 2*d_max + sqrt(-2*c*r_r*r_s + r_r**2 + r_s**2)
    "beta_r_lower": ("add",
        ("mul", ("rat", 2, 1), ("sym", "d_max")),
        ("sqrt",
            ("add",
                ("mul", ("rat", -2, 1), ("sym", "c"), ("sym", "r_r"), ("sym", "r_s")),
                ("pow", ("sym", "r_r"), 2),
                ("pow", ("sym", "r_s"), 2),
            ),
        ),
    ),
    # Lemma V.3 (2), Eq. 15: r_r^safe + r_r c
    # beta_r_upper = c*r_r + r_s
    "beta_r_upper": ("add", ("mul", ("sym", "c"), ("sym", "r_r")), ("sym", "r_s")),
    # Lemma V.3 (3), Eq. 17, r_s = r_r^safe
    # d_max_bound = c*r_r/2 + r_s/2 - sqrt(-2*c*r_r*r_s + r_r**2 + r_s**2)/2
    "d_max_bound": ("add",
        ("mul",
            ("rat", -1, 2),
            ("sqrt",
                ("add",
                    ("mul", ("rat", -2, 1), ("sym", "c"), ("sym", "r_r"), ("sym", "r_s")),
                    ("pow", ("sym", "r_r"), 2),
                    ("pow", ("sym", "r_s"), 2),
                ),
            ),
        ),
        ("mul", ("rat", 1, 2), ("sym", "c"), ("sym", "r_r")),
        ("mul", ("rat", 1, 2), ("sym", "r_s")),
    ),
    # Lemma V.5 (1), Eq. 18: argument of acos; n_g <= n_0 iff capacity_cos >= cos(2 pi / n_g) (n_g >= 2)
    # capacity_cos = 1 - (beta_r + r_r)**2/(2*R**2)
    "capacity_cos": ("add",
        ("rat", 1, 1),
        ("mul",
            ("rat", -1, 2),
            ("pow", ("add", ("sym", "beta_r"), ("sym", "r_r")), 2),
            ("pow", ("sym", "R"), -2),
        ),
    ),
    # Lemma V.5 (2): r_g^safe + 2 d_max, r_s = r_g^safe (a premise)
    # annulus_min = 2*d_max + r_s
    "annulus_min": ("add", ("mul", ("rat", 2, 1), ("sym", "d_max")), ("sym", "r_s")),
    # Lemma V.5 (1), Eq. 18 (display only)
    # n0 = 2*pi/acos(1 - (beta_r + r_r)**2/(2*R**2))
    "n0": ("mul",
        ("rat", 2, 1),
        ("pi",),
        ("pow",
            ("acos",
                ("add",
                    ("rat", 1, 1),
                    ("mul",
                        ("rat", -1, 2),
                        ("pow", ("add", ("sym", "beta_r"), ("sym", "r_r")), 2),
                        ("pow", ("sym", "R"), -2),
                    ),
                ),
            ),
            -1,
        ),
    ),
}
