"""Wave channels with timing laws: the correction option's error paths."""

import numpy as np
import pytest

import wavecontrol as wc


def test_wave_channel_timing_error_paths():
    law = wc.varying_delay(lambda t: 0.2 + 0.1 * np.sin(t), max_delay=0.3,
                           min_delay=0.1)
    with pytest.raises(ValueError, match="neither T12 nor T21"):
        wc.wave_channel("scattering", 1.0, 1.0, T12=0.2, T21=0.2, b=1.0,
                        correction=True)
    with pytest.raises(ValueError, match="neither T12 nor T21"):
        wc.wave_channel("scattering", 1.0, 1.0, T12=wc.sampled(0.1),
                        T21=0.2, b=1.0, correction=True)
    with pytest.raises(TypeError, match="correction must be True or False"):
        wc.wave_channel("scattering", 1.0, 1.0, T12=law, T21=law, b=1.0,
                        correction="yes")
    with pytest.raises(TypeError, match="is a function"):
        wc.wave_channel("scattering", 1.0, 1.0, T12=lambda t: 0.2, T21=0.2,
                        b=1.0)
    two = wc.varying_delay(lambda t: 0.2 + 0 * t, max_delay=np.full(2, 0.3))
    with pytest.raises(ValueError, match="spans 2 channels"):
        wc.wave_channel("scattering", 1.0, 1.0, T12=two, T21=0.2, b=1.0)


def test_correction_does_not_change_the_user_law():
    law = wc.varying_delay(lambda t: 0.2 + 0.1 * np.sin(t), max_delay=0.3,
                           min_delay=0.1)
    ch = wc.wave_channel("scattering", 1.0, 1.0, T12=law, T21=law, b=1.0,
                         correction=True)
    assert not law.correction
    assert all(tc.law.correction for tc in ch.timing)
    np.testing.assert_array_equal(ch.T12, [0.3])
