"""Robot.from_dh from arrays: the built-in PUMA 560 read from its file and from the same
numbers as arrays gives the same dynamics to the bit; the paper's arm as a DH table gives the
closed form's; bad arrays get the DH file loader's messages."""

import math

import numpy as np
import pytest

import fuzzytrack as ft

STATES = np.random.default_rng(7).uniform(-1.5, 1.5, size=(3, 20, 6))


def puma_arrays(root):
    """robots/puma560.toml turned into from_dh's arguments, motor-side values reflected to the
    joint as the file's documentation says (armature = Jm G^2, damping = B G^2, friction =
    (|Tc+| + |Tc-|) / 2 |G|)."""
    tomllib = pytest.importorskip("tomllib")
    f = tomllib.loads((root / "robots/puma560.toml").read_text())
    links = f["link"]
    assert f["convention"] == "standard" and len(links) == 6

    def inertia(t):
        ixy, ixz, iyz = (t.get(k, 0.0) for k in ("ixy", "ixz", "iyz"))
        return [[t["ixx"], ixy, ixz], [ixy, t["iyy"], iyz], [ixz, iyz, t["izz"]]]

    return dict(
        table=[[l["a"], math.radians(l["alpha_deg"]), l["d"], 0.0] for l in links],
        masses=[l["mass"] for l in links],
        coms=[l["com"] for l in links],
        inertias=[inertia(l["inertia"]) for l in links],
        qlim=[[math.radians(x) for x in l["qlim_deg"]] for l in links],
        armature=[l["motor_inertia"] * l["gear_ratio"] * l["gear_ratio"] for l in links],
        damping=[l["motor_viscous"] * l["gear_ratio"] * l["gear_ratio"] for l in links],
        friction=[0.5 * (abs(l["motor_coulomb"][0]) + abs(l["motor_coulomb"][1])) * abs(l["gear_ratio"]) for l in links],
        waive_triangle_inequality=[l.get("waive_triangle_inequality", False) for l in links],
        link_names=[l["name"] for l in links],
        joint_names=[l["joint_name"] for l in links],
        name=f["name"],
    )


def test_puma560_from_arrays_is_the_builtin_to_the_bit(root):
    builtin = ft.Robot.builtin("puma560")
    kw = puma_arrays(root)
    table = kw.pop("table")
    arrays = ft.Robot.from_dh(table, **kw)
    assert arrays.dof == 6 and arrays.joint_names == builtin.joint_names
    q, qd, qdd = STATES
    assert np.array_equal(arrays.rnea(q, qd, qdd), builtin.rnea(q, qd, qdd))
    assert np.array_equal(arrays.crba(q), builtin.crba(q))
    assert np.array_equal(arrays.gravity(q), builtin.gravity(q))
    assert np.array_equal(arrays.fk(q), builtin.fk(q))
    # The file itself, through the same entry point.
    assert np.array_equal(ft.Robot.from_dh(root / "robots/puma560.toml").rnea(q, qd, qdd), builtin.rnea(q, qd, qdd))
    # Not an echo: the armature is in the model (without it M changes by it on the diagonal).
    bare = ft.Robot.from_dh(table, **{**kw, "armature": 0.0})
    np.testing.assert_allclose(np.diagonal(builtin.crba(q) - bare.crba(q), axis1=1, axis2=2),
                               np.broadcast_to(kw["armature"], (20, 6)), rtol=1e-12, atol=1e-12)


def test_the_paper_arm_as_a_dh_table_is_the_closed_form():
    # Table 2: l = (0.154, 0.205) m, l_c = (0.154, 0.1025) m from the proximal joint, so in
    # DH frame i (at the far end of link i, x along it) the centre of mass is at l_c - l.
    # Joint axes along z, gravity along -z: a horizontal arm, as the paper's.
    l, lc, m, izz = [0.154, 0.205], [0.154, 0.1025], [0.471, 0.096], [0.00093, 0.00033]
    arm = ft.Robot.from_dh(
        [[l[0], 0, 0, 0], [l[1], 0, 0, 0]],
        masses=m,
        coms=[[lc[0] - l[0], 0, 0], [lc[1] - l[1], 0, 0]],
        inertias=[[1e-6, izz[0], izz[0]], [1e-6, izz[1], izz[1]]],  # thin rods along x
    )
    closed = ft.Robot.builtin("planar2")
    q, qd, qdd = (s[:, :2] for s in STATES)
    np.testing.assert_allclose(arm.crba(q), closed.crba(q), rtol=0, atol=1e-14)
    np.testing.assert_allclose(arm.rnea(q, qd, qdd), closed.rnea(q, qd, qdd), rtol=0, atol=1e-13)
    # The modified convention: the same arm, row i holding a_(i-1) (frame 0 on joint 1).
    mdh = ft.Robot.from_dh(
        [[0, 0, 0, 0], [l[0], 0, 0, 0]],
        masses=m,
        coms=[[lc[0], 0, 0], [lc[1], 0, 0]],
        inertias=[[1e-6, izz[0], izz[0]], [1e-6, izz[1], izz[1]]],
        convention="modified",
    )
    np.testing.assert_allclose(mdh.rnea(q, qd, qdd), closed.rnea(q, qd, qdd), rtol=0, atol=1e-13)


def dh_file(tmp_path, mass, ixx="0.13"):
    path = tmp_path / "arm.toml"
    path.write_text(f"""
name = "dh"
convention = "standard"
[[link]]
name = "link1"
a = 0.3
mass = 1.0
inertia = {{ ixx = 0.01, iyy = 0.01, izz = 0.01 }}
[[link]]
name = "link2"
a = 0.2
mass = {mass}
inertia = {{ ixx = {ixx}, iyy = 0.01, izz = 0.01 }}
""")
    return path


def message(excinfo):
    return str(excinfo.value).split(": ", 1)[1]


@pytest.mark.parametrize("mass,ixx", [("-1.0", "0.01"), ("nan", "0.01"), ("1.0", "0.5")])
def test_bad_arrays_get_the_file_loaders_messages(tmp_path, mass, ixx):
    with pytest.raises(ft.RobotError) as from_file:
        ft.Robot.from_dh(dh_file(tmp_path, mass, ixx))
    with pytest.raises(ft.RobotError) as from_arrays:
        ft.Robot.from_dh(
            [[0.3, 0, 0, 0], [0.2, 0, 0, 0]],
            masses=[1.0, float(mass)],
            coms=np.zeros((2, 3)),
            inertias=[[0.01, 0.01, 0.01], [float(ixx), 0.01, 0.01]],
        )
    assert str(from_arrays.value).startswith("Robot.from_dh: link[1]")
    assert message(from_arrays) == message(from_file)


def test_shape_and_option_errors():
    ok = dict(masses=[1.0], coms=[[0, 0, 0]], inertias=[[0.01, 0.01, 0.01]])
    with pytest.raises(ft.ShapeError, match=r"table: shape \[1, 3\]; expected \(n, 4\)"):
        ft.Robot.from_dh([[0.3, 0, 0]], **ok)
    with pytest.raises(ft.ShapeError, match=r"masses: shape \[2\]; expected \(1,\)"):
        ft.Robot.from_dh([[0.3, 0, 0, 0]], **{**ok, "masses": [1.0, 2.0]})
    with pytest.raises(ft.ShapeError, match=r"inertias: shape \[1, 2\]; expected \(1, 3, 3\)"):
        ft.Robot.from_dh([[0.3, 0, 0, 0]], **{**ok, "inertias": [[0.01, 0.01]]})
    with pytest.raises(ft.RobotError, match="not symmetric"):
        ft.Robot.from_dh([[0.3, 0, 0, 0]], **{**ok, "inertias": [[[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.01]]]})
    with pytest.raises(ft.RobotError, match='convention = "craig"'):
        ft.Robot.from_dh([[0.3, 0, 0, 0]], **ok, convention="craig")
    with pytest.raises(ft.RobotError, match=r'joints\[0\] = "X"'):
        ft.Robot.from_dh([[0.3, 0, 0, 0]], **ok, joints="X")
    with pytest.raises(ft.RobotError, match="needs masses, coms and inertias"):
        ft.Robot.from_dh([[0.3, 0, 0, 0]])
    # A prismatic joint: d is the offset q adds to; its gravity load is m g along z.
    slider = ft.Robot.from_dh([[0, 0, 0.1, 0]], **{**ok, "masses": [2.0]}, joints="P")
    np.testing.assert_allclose(slider.gravity([0.05]), [2.0 * 9.81], rtol=1e-12)
