# SPDX-License-Identifier: MIT
"""FrozenPolicy from Python acts exactly as the C++ FrozenPolicy on the same record."""

import numpy as np
import pytest

import pggpm


def test_act_equals_cpp_bit_for_bit(cpp_reference, tmp_path):
    record = tmp_path / "policy.pggpm"
    cpp_reference("policy-make", 3, record)
    policy = pggpm.FrozenPolicy.load(record)
    assert (policy.observation_dim, policy.action_dim) == (3, 1)
    obs = np.random.default_rng(0).uniform(-8, 8, size=(64, 3)).astype(np.float32)
    obs.tofile(tmp_path / "obs.f32")
    cpp_reference("policy-act", record, tmp_path / "obs.f32", tmp_path / "act.f32")
    want = np.fromfile(tmp_path / "act.f32", dtype=np.float32).reshape(64, 1)
    np.testing.assert_array_equal(policy.act(obs), want)
    np.testing.assert_array_equal(policy.act(obs[5]), want[5])
    assert np.abs(want).max() > 0.1 and np.abs(want).max() <= 2.0  # a real policy within the bounds


def test_a_damaged_record_is_refused_by_name(cpp_reference, tmp_path):
    record = tmp_path / "policy.pggpm"
    cpp_reference("policy-make", 3, record)
    data = bytearray(record.read_bytes())
    data[len(data) // 2] ^= 0x40
    with pytest.raises(ValueError, match="checksum"):
        pggpm.FrozenPolicy.load(bytes(data))
