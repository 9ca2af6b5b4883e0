# SPDX-License-Identifier: MIT
"""SparseOnlineGP from Python: the same model and predictions as the C++ library, bit for
bit; records that move both ways; the exact GP where the basis holds every point; the
marginal likelihood of the learned hyper-parameters against a NumPy computation."""

import numpy as np
import pytest

import pggpm


def pendulum_like_data(n, seed):
    rng = np.random.default_rng(seed)
    theta, thdot, u = rng.uniform(-np.pi, np.pi, n), rng.uniform(-8, 8, n), rng.uniform(-2, 2, n)
    X = np.stack([np.cos(theta), np.sin(theta), thdot, u], axis=1)
    new_thdot = np.clip(thdot + (15 * np.sin(theta) + 3 * u) * 0.05, -8, 8)
    new_theta = theta + new_thdot * 0.05
    Y = np.stack([np.cos(new_theta), np.sin(new_theta), new_thdot], axis=1) - X[:, :3]
    return X, Y


def model(budget=150):
    return pggpm.SparseOnlineGP(3, 1, 3, length_scales=[0.8, 0.8, 3.0, 3.0], noise_variance=1e-3, budget=budget,
                                novelty_threshold=1e-3)


def test_training_and_prediction_equal_cpp_bit_for_bit(cpp_reference, tmp_path):
    X, Y = pendulum_like_data(400, 0)
    Q, _ = pendulum_like_data(60, 1)
    gp = model()
    (tmp_path / "empty.sogp").write_bytes(gp.save())
    X.tofile(tmp_path / "X.f64")
    Y.tofile(tmp_path / "Y.f64")
    Q.tofile(tmp_path / "Q.f64")
    gp.add_batch(X, Y)
    assert gp.size == 150 and gp.stats["projected"] > 0  # the budget filled: both kinds of update ran
    mean, variance = gp.predict(Q)
    cpp_reference("gp", 3, 1, 3, tmp_path / "empty.sogp", tmp_path / "X.f64", tmp_path / "Y.f64", tmp_path / "Q.f64",
                  tmp_path / "cpp.sogp", tmp_path / "mean.f64", tmp_path / "var.f64")
    assert (tmp_path / "cpp.sogp").read_bytes() == gp.save()  # the same posterior, byte for byte
    np.testing.assert_array_equal(mean, np.fromfile(tmp_path / "mean.f64").reshape(60, 3))
    np.testing.assert_array_equal(variance, np.fromfile(tmp_path / "var.f64"))
    np.testing.assert_array_equal(gp.predict_mean(Q), mean)  # the mean does not depend on the variance


def test_records_move_both_ways(cpp_reference, tmp_path):
    X, Y = pendulum_like_data(200, 2)
    Q, _ = pendulum_like_data(30, 3)
    gp = model()
    gp.add_batch(X, Y)
    gp.save_file(tmp_path / "py.sogp")
    Q.tofile(tmp_path / "Q.f64")
    cpp_reference("gp-load", 3, 1, 3, tmp_path / "py.sogp", tmp_path / "Q.f64", tmp_path / "mean.f64",
                  tmp_path / "var.f64")
    mean, variance = gp.predict(Q)
    np.testing.assert_array_equal(mean, np.fromfile(tmp_path / "mean.f64").reshape(30, 3))
    np.testing.assert_array_equal(variance, np.fromfile(tmp_path / "var.f64"))
    # and back: the C++ program's record (trained in C++) loads in Python
    empty = model()
    (tmp_path / "empty.sogp").write_bytes(empty.save())
    X.tofile(tmp_path / "X.f64")
    Y.tofile(tmp_path / "Y.f64")
    cpp_reference("gp", 3, 1, 3, tmp_path / "empty.sogp", tmp_path / "X.f64", tmp_path / "Y.f64", tmp_path / "Q.f64",
                  tmp_path / "cpp.sogp", tmp_path / "m2.f64", tmp_path / "v2.f64")
    loaded = pggpm.SparseOnlineGP.load(tmp_path / "cpp.sogp")
    assert (loaded.size, loaded.config) == (gp.size, gp.config)
    m2, v2 = loaded.predict(Q)
    np.testing.assert_array_equal(m2, mean)
    np.testing.assert_array_equal(v2, variance)


def test_full_basis_is_the_exact_gp():
    X, Y = pendulum_like_data(120, 4)
    Q, _ = pendulum_like_data(25, 5)
    gp = pggpm.SparseOnlineGP(3, 1, 3, length_scales=[0.8, 0.8, 3.0, 3.0], noise_variance=1e-2, budget=500)
    gp.add_batch(X, Y)
    assert gp.size == 120

    def k(A, B):
        d = (A[:, None, :] - B[None, :, :]) / np.array([0.8, 0.8, 3.0, 3.0])
        return np.exp(-0.5 * (d ** 2).sum(-1))
    A = k(X, X) + 1e-2 * np.eye(120)
    mean, variance = gp.predict(Q)
    np.testing.assert_allclose(mean, k(Q, X) @ np.linalg.solve(A, Y), rtol=1e-7, atol=1e-9)
    Ks = k(Q, X)
    exact_var = 1.0 - np.einsum("ij,ji->i", Ks, np.linalg.solve(A, Ks.T))
    np.testing.assert_allclose(variance, exact_var, rtol=1e-6, atol=1e-10)


def test_learned_hyperparameters_and_their_likelihood():
    X, Y = pendulum_like_data(150, 6)
    result = pggpm.fit_hyperparameters(X, Y, length_scales=[1.0] * 4, noise_variance=1e-2)
    assert result["ok"] and result["log_likelihood"] > result["initial_log_likelihood"]
    alpha, scales, noise = result["signal_variance"], np.array(result["length_scales"]), result["noise_variance"]
    d = (X[:, None, :] - X[None, :, :]) / scales
    A = alpha * np.exp(-0.5 * (d ** 2).sum(-1)) + noise * np.eye(len(X))
    _, logdet = np.linalg.slogdet(A)
    lml = sum(-0.5 * y @ np.linalg.solve(A, y) - 0.5 * logdet - 0.5 * len(X) * np.log(2 * np.pi) for y in Y.T)
    assert result["log_likelihood"] == pytest.approx(lml, rel=1e-8)
