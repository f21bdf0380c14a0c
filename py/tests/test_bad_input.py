"""Bad input raises the documented exception, never a panic."""

import numpy as np
import pytest

import cooparm

I2 = np.eye(2)
A = [[0.0, 1.0], [0.0, 0.0]]
B = [[0.0], [1.0]]


def test_tree():
    for cls in (cooparm.ShapeError, cooparm.NonFiniteError, cooparm.InvalidInputError,
                cooparm.ModelError, cooparm.ConfigError):
        assert issubclass(cls, cooparm.CooparmError) and issubclass(cls, ValueError)
    for cls in (cooparm.RiccatiError, cooparm.SolverError, cooparm.SimulationError):
        assert issubclass(cls, cooparm.CooparmError) and not issubclass(cls, ValueError)
    assert issubclass(cooparm.NotStabilisableError, cooparm.RiccatiError)
    assert issubclass(cooparm.NotDetectableError, cooparm.RiccatiError)


@pytest.mark.parametrize("call", [
    lambda: cooparm.care([1.0, 2.0], B, I2, [[1]]),            # 1-D A
    lambda: cooparm.care(np.ones((2, 3)), B, I2, [[1]]),       # non-square A
    lambda: cooparm.care(A, np.ones((3, 1)), I2, [[1]]),       # B rows mismatch
    lambda: cooparm.care(A, B, np.eye(3), [[1]]),              # Q size mismatch
    lambda: cooparm.care(A, B, I2, np.eye(2)),                 # R size mismatch
    lambda: cooparm.lyap(np.ones((2, 3)), I2),
    lambda: cooparm.lyap(A, np.eye(3)),
    lambda: cooparm.sylvester(I2, np.eye(3), np.ones((3, 2))),
    lambda: cooparm.expm(np.ones((2, 3))),
    lambda: cooparm.expm(np.ones((2, 2, 2))),
    lambda: cooparm.care(A, np.zeros((2, 0)), I2, np.zeros((0, 0))),  # states, no input
    lambda: cooparm.psa_series(A, B, I2, [[1]], np.eye(3)),     # dA0 size mismatch
    lambda: cooparm.finite_horizon_gain(A, B, I2, [[1]], np.eye(3), 1.0),
    lambda: cooparm.Robot.scout().mass_matrix(np.zeros(5)),
    lambda: cooparm.Robot.scout().mass_matrix(np.zeros((6, 1))),
    lambda: cooparm.Robot.scout().coriolis_matrix(np.zeros(6), np.zeros(7)),
    lambda: cooparm.Robot.scout().inverse_kinematics(0, [0.1, 0.2]),
])
def test_shape_errors(call):
    with pytest.raises(cooparm.ShapeError):
        call()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite(bad):
    An = np.array(A)
    An[0, 0] = bad
    for call in (
        lambda: cooparm.care(An, B, I2, [[1]]),
        lambda: cooparm.lyap(An, I2),
        lambda: cooparm.sylvester(An, I2, I2),
        lambda: cooparm.expm(An),
        lambda: cooparm.finite_horizon_gain(A, B, I2, [[1]], I2, bad),
        lambda: cooparm.Robot.scout().gravity([0, 0, bad, 0, 0, 0]),
        lambda: cooparm.Robot.scout().jacobian([0, 0, 0, 0, bad, 0], "r_ee"),
    ):
        with pytest.raises(cooparm.NonFiniteError):
            call()


def test_invalid_weights():
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.care(A, B, [[1.0, 0.5], [0.0, 1.0]], [[1]])  # Q not symmetric
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.care(A, B, I2, [[-1.0]])  # R not positive definite
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.finite_horizon_gain(A, B, I2, [[1]], I2, -1.0)  # negative time to go


@pytest.mark.parametrize("text", [
    "<robot",                                  # not XML
    "<robot name='x'></robot>",                # no links
    cooparm.SCOUT_URDF.replace('<mass value="', '<mass value="-', 1),  # negative mass
])
def test_bad_urdf_is_model_error(text):
    with pytest.raises(cooparm.ModelError) as e:
        cooparm.Robot.from_urdf(text)
    assert isinstance(e.value, ValueError)


def test_unknown_end_effector_and_missing_file(tmp_path):
    with pytest.raises(cooparm.ModelError):
        cooparm.Robot.from_urdf(cooparm.SCOUT_URDF, ["r_ee", "nope"])
    with pytest.raises(cooparm.ModelError):
        cooparm.Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(cooparm.ModelError):
        cooparm.Robot.scout().jacobian(np.zeros(6), "nope")
    with pytest.raises(cooparm.ModelError):
        cooparm.Robot.scout().jacobian(np.zeros(6), 7)


def test_unreachable_ik():
    with pytest.raises(cooparm.ModelError):
        cooparm.Robot.scout().inverse_kinematics("r_ee", [5.0, 0.0, 0.0])
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.Robot.scout().inverse_kinematics("r_ee", [0.2, -0.1, 0.1], elbow="sideways")


def test_config_errors(tmp_path):
    with pytest.raises(cooparm.ConfigError):
        cooparm.simulate({"no_such_section": {}})
    with pytest.raises(cooparm.ConfigError):
        cooparm.simulate({"dlcc": {"no_such_key": 1}})
    with pytest.raises(cooparm.ConfigError):
        cooparm.simulate({"dlcc": {"error_tolerance": -1.0}})
    with pytest.raises(cooparm.ConfigError):
        cooparm.simulate({"dlcc": {"step": "big"}})
    with pytest.raises(cooparm.ConfigError):
        cooparm.simulate(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[dlcc]\nstep = \n")
    with pytest.raises(cooparm.ConfigError):
        cooparm.dlcc(bad)
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.simulate(controller="pid")
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.simulate(payload=-1.0)
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.simulate(timing="hourly")


def test_any_array_like_is_accepted():
    K1 = cooparm.care(((0, 1), (0, 0)), [[0], [1]], [[1, 0], [0, 1]], [[1]])  # ints, tuples
    K2 = cooparm.care(np.array(A, dtype=np.float32), np.asfortranarray(B), I2, 1.0 * np.eye(1))
    np.testing.assert_allclose(K1, K2, rtol=1e-6)
    assert K1.dtype == np.float64
    view = np.eye(4)[::2, ::2]  # non-contiguous
    np.testing.assert_allclose(cooparm.expm(view), np.e * np.eye(2), rtol=1e-14)
