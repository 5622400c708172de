"""Symbolic proof of the seed paper's double-support closed form (sympy).

The closed form is rebuilt here from the corrected equilibrium equations, not from
the implementation: forces parallel to the resultant (9)/(11), the lever rule (10),
contact points offset from the ankle points by (dx_k, dy_k) on the flat ground, and
the moment mismatch shared equally, s_1 dx_1 = s_2 dx_2 (and the same in y). Solving
the two horizontal moment equations for the offsets yields (14a) and (14b); then the
six residuals are simplified.
"""

import numpy as np
import pytest
import sympy as sp

import grfdist

m, g, h0 = sp.symbols("m g h_0", positive=True)
cx, cy, cz, ax, ay, az = sp.symbols("c_x c_y c_z a_x a_y a_z", real=True)
lx, ly, lz = sp.symbols("L_x L_y L_z", real=True)
x1, y1, x2, y2 = sp.symbols("x_F1 y_F1 x_F2 y_F2", real=True)
u, v = sp.symbols("u v", real=True)  # shared mismatch: s_k dx_k = u, s_k dy_k = v

c = sp.Matrix([cx, cy, cz])
ldot = sp.Matrix([lx, ly, lz])
force = m * sp.Matrix([ax, ay, az + g])  # F = m (c'' - g)
moment = c.cross(force) + ldot  # M_O = c x F + Ldot_G


def closed_form(with_ldot: bool):
    """Forces and contact points of the closed form, derived from the equations."""
    m_o = moment if with_ldot else c.cross(force)
    # ZMP on z = 0: the horizontal moment of the demand about it vanishes
    xz, yz = sp.symbols("x_z y_z", real=True)
    zmp_sol = sp.solve([(m_o - sp.Matrix([xz, yz, 0]).cross(force))[i] for i in (0, 1)], [xz, yz])
    x_zmp, y_zmp = zmp_sol[xz], zmp_sol[yz]
    s1 = (y_zmp - y2) / (y1 - y2)  # eq. (10)
    s2 = 1 - s1
    # unknown offsets with the equal-sharing assumption dx_k = u / s_k, dy_k = v / s_k
    p1 = sp.Matrix([x1 + u / s1, y1 + v / s1, 0])
    p2 = sp.Matrix([x2 + u / s2, y2 + v / s2, 0])
    f1, f2 = s1 * force, s2 * force  # eqs. (9), (11)
    total = p1.cross(f1) + p2.cross(f2)
    offsets = sp.solve([sp.simplify(total[0] - m_o[0]), sp.simplify(total[1] - m_o[1])], [u, v], dict=True)
    assert len(offsets) == 1
    sub = offsets[0]
    p1, p2 = p1.subs(sub), p2.subs(sub)
    return dict(f1=f1, f2=f2, p1=p1, p2=p2, s1=s1, s2=s2, x_zmp=x_zmp, y_zmp=y_zmp,
                u=sub[u], v=sub[v], m_o=m_o)


def residual(cf):
    res_f = cf["f1"] + cf["f2"] - force
    res_m = cf["p1"].cross(cf["f1"]) + cf["p2"].cross(cf["f2"]) - cf["m_o"]
    return [sp.simplify(e) for e in list(res_f) + list(res_m)]


@pytest.fixture(scope="module")
def flat():
    return closed_form(with_ldot=False)


@pytest.fixture(scope="module")
def with_ldot():
    return closed_form(with_ldot=True)


def test_14b_reduces_to_zero_and_14a_is_the_shared_x_mismatch(flat):
    assert sp.simplify(flat["v"]) == 0  # dy_k = v / s_k = 0
    fz1, fz2 = flat["f1"][2], flat["f2"][2]
    x14a = -(fz1 * (x1 - flat["x_zmp"]) + fz2 * (x2 - flat["x_zmp"]))
    # (14a): dx_k = x14a / (2 f_z,k)
    assert sp.simplify(flat["p1"][0] - x1 - x14a / (2 * fz1)) == 0
    assert sp.simplify(flat["p2"][0] - x2 - x14a / (2 * fz2)) == 0


def test_all_six_equations_hold_without_angular_momentum(flat):
    assert residual(flat) == [0] * 6


def test_only_the_documented_yaw_residual_remains_with_angular_momentum(with_ldot):
    res = residual(with_ldot)
    assert res[:5] == [0] * 5
    documented = -(ldot.dot(sp.Matrix([ax, ay, az + g]))) / (az + g)
    assert sp.simplify(res[5] - documented) == 0


def test_implementation_matches_the_symbolic_closed_form(with_ldot):
    rng = np.random.default_rng(7)
    symbols = [m, g, h0, cx, cy, cz, ax, ay, az, lx, ly, lz, x1, y1, x2, y2]
    exprs = [with_ldot[k] for k in ("f1", "f2", "p1", "p2")]
    evaluate = sp.lambdify(symbols, exprs, "numpy")
    for _ in range(20):
        vals = dict(m=rng.uniform(5, 80), g=9.81, h0=rng.uniform(0.02, 0.1),
                    cx=rng.uniform(-0.1, 0.3), cy=rng.uniform(-0.05, 0.05), cz=rng.uniform(0.3, 1.0),
                    ax=rng.uniform(-1, 1), ay=rng.uniform(-1, 1), az=rng.uniform(-2, 2),
                    lx=rng.uniform(-3, 3), ly=rng.uniform(-3, 3), lz=rng.uniform(-1, 1),
                    x1=rng.uniform(0.1, 0.4), y1=rng.uniform(0.06, 0.2),
                    x2=rng.uniform(-0.1, 0.1), y2=rng.uniform(-0.2, -0.06))
        f1, f2, p1, p2 = (np.asarray(e, dtype=float).ravel() for e in evaluate(*vals.values()))
        problem = grfdist.Problem.from_arrays(
            mass=vals["m"], gravity=vals["g"],
            com=[[vals["cx"], vals["cy"], vals["cz"]]], com_acc=[[vals["ax"], vals["ay"], vals["az"]]],
            angmom_rate=[[vals["lx"], vals["ly"], vals["lz"]]],
            contact_positions=[[[vals["x1"], vals["y1"], 0.0], [vals["x2"], vals["y2"], 0.0]]],
            support=[[True, True]], half_length=0.11, half_width=0.05, friction=0.8,
            ankle_offset=[[0, 0, vals["h0"]]] * 2)
        sol = grfdist.solve(problem, "zielinska_trojnacki")
        np.testing.assert_allclose(sol.forces[0], [f1, f2], rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(sol.cops[0], [p1, p2], rtol=1e-10, atol=1e-10)
