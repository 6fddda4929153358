"""Wave-variable channels: the transforms (`transforms`), channels and
couplings built from them (`channels`), and their energy and the paper's
differential length (`energy`)."""

from .transforms import (REFLECTING_FORMS, WAVE_FORMS, feedback_wave,
                         negative_wave, original_wave, scattering_wave,
                         tau_wave)
from .channels import CoupledSystem, WaveChannel, couple, wave_channel
from .energy import (ChannelEnergy, DifferentialLength, channel_energy,
                     differential_length)

__all__ = [
    "original_wave", "feedback_wave", "tau_wave", "negative_wave",
    "scattering_wave", "WAVE_FORMS", "REFLECTING_FORMS",
    "WaveChannel", "CoupledSystem", "wave_channel", "couple",
    "ChannelEnergy", "DifferentialLength", "channel_energy",
    "differential_length",
]
