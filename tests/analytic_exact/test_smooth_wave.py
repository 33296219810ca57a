"""Periodic simple wave: SWE residual, Riemann invariant, conservation, breaking time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim.analytic import simple_wave, simple_wave_breaking_time, smooth_initial_wave

from ._swe_fd import residual_1d

G = 9.81
H0, AMP, LENGTH = 1.0, 0.1, 10.0


def _wave(x, t, g=G):
    return simple_wave(x, t, h0=H0, amp=AMP, length=LENGTH, g=g)


def test_initial_state():
    x = np.linspace(0, LENGTH, 101)
    h, u = smooth_initial_wave(x, h0=H0, amp=AMP, length=LENGTH)
    np.testing.assert_allclose(h, H0 + AMP * np.sin(2 * np.pi * x / LENGTH), rtol=1e-15)
    np.testing.assert_allclose(u, 2 * (np.sqrt(G * h) - np.sqrt(G * H0)), atol=1e-15)


@pytest.mark.parametrize("fraction", [0.3, 0.9])
def test_simple_wave_satisfies_swe(fraction):
    t_b = simple_wave_breaking_time(h0=H0, amp=AMP, length=LENGTH)
    x = np.linspace(0, LENGTH, 400, endpoint=False)
    t = np.full_like(x, fraction * t_b)
    mass, momentum = residual_1d(_wave, x, t, dx=1e-5 * LENGTH, dt=1e-5 * t_b, g=G)
    c0 = math.sqrt(G * H0)
    mass_scale = AMP * c0 / LENGTH  # size of h_t
    momentum_scale = G * H0 * AMP / LENGTH  # size of (g h^2 / 2)_x
    assert np.max(np.abs(mass)) / mass_scale < 1e-5
    assert np.max(np.abs(momentum)) / momentum_scale < 1e-5
    # a wave computed with a 2 % wrong gravity fails the same check
    _, bad = residual_1d(lambda xx, tt: _wave(xx, tt, g=1.02 * G), x, t,
                         dx=1e-5 * LENGTH, dt=1e-5 * t_b, g=G)
    assert np.max(np.abs(bad)) / momentum_scale > 1e-3


def test_invariant_periodicity_and_conservation():
    t_b = simple_wave_breaking_time(h0=H0, amp=AMP, length=LENGTH)
    x = np.linspace(0, LENGTH, 512, endpoint=False)
    h0_, u0_ = _wave(x, 0.0)
    mass0, mom0 = np.mean(h0_), np.mean(h0_ * u0_)
    for t in (0.25 * t_b, 0.75 * t_b):
        h, u = _wave(x, t)
        np.testing.assert_allclose(u - 2 * np.sqrt(G * h), -2 * math.sqrt(G * H0), atol=1e-13)
        hp, up = _wave(x + LENGTH, t)
        np.testing.assert_allclose(hp, h, rtol=1e-13)
        np.testing.assert_allclose(up, u, rtol=1e-12, atol=1e-14)
        # the rectangle rule is spectrally accurate for smooth periodic functions
        assert np.mean(h) == pytest.approx(mass0, rel=1e-12)
        assert np.mean(h * u) == pytest.approx(mom0, rel=1e-10)
    assert mass0 == pytest.approx(H0, rel=1e-14)


def test_breaking_time():
    t_b = simple_wave_breaking_time(h0=H0, amp=AMP, length=LENGTH)
    # brute force: characteristics x = xi + (3 c(xi) - 2 c0) t first cross at -1 / min(lambda')
    xi = np.linspace(0, LENGTH, 2_000_001)
    lam = 3 * np.sqrt(G * (H0 + AMP * np.sin(2 * np.pi * xi / LENGTH)))
    slope = np.gradient(lam, xi)
    assert t_b == pytest.approx(-1 / slope.min(), rel=1e-8)
    # the profile steepens without bound as t -> t_b
    x = np.linspace(0, LENGTH, 20001)
    steep = [np.max(np.abs(np.diff(_wave(x, f * t_b)[0]))) for f in (0.9, 0.99)]
    assert steep[1] > 5 * steep[0]
    with pytest.raises(ValueError, match="breaking time"):
        _wave(x, t_b)
    assert simple_wave_breaking_time(h0=H0, amp=0.0, length=LENGTH) == math.inf
    assert simple_wave_breaking_time(h0=H0, amp=-AMP, length=LENGTH) == t_b


def test_simple_wave_rejects_bad_input():
    with pytest.raises(ValueError, match="amp"):
        simple_wave(0.0, 0.0, h0=1.0, amp=1.0)
    with pytest.raises(ValueError, match="t must"):
        simple_wave(0.0, -0.1)
