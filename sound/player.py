"""A SoundFont sample player: voices (``sounding.Voice``) -> stereo audio.

Each voice plays the zones of the preset that cover its key and velocity: the zone's
sample resampled to the key's pitch (linear interpolation), looped as the zone says,
shaped by the zone's volume envelope (delay, attack, hold, decay to the sustain level,
release from the voice's release) and its attenuation, panned, and mixed at its start.
"""

import numpy as np

from . import sf2
from .constants import PEAK, RELEASE_FLOOR_DB, SAMPLE_RATE, VELOCITY_ATTENUATION_CB
from .sounding import Voice


def _seconds(timecents: float) -> float:
    return float(2.0 ** (timecents / 1200.0))


def velocity_attenuation_db(velocity: int) -> float:
    return min(40.0 * np.log10(127.0 / max(1, velocity)), VELOCITY_ATTENUATION_CB / 10.0)


def _envelope_db(z: sf2.Zone, key: int, n: int, release: float, rate: int):
    """(attenuation in dB, linear attack factor) per output sample of one zone's voice;
    the attack factor for its first samples only where it is 1.0 after them."""
    t = np.arange(n) / rate
    delay, attack = _seconds(z.get(sf2.DELAY_VOL)), _seconds(z.get(sf2.ATTACK_VOL))
    hold = _seconds(z.get(sf2.HOLD_VOL) + z.get(sf2.KEYNUM_TO_HOLD) * (60 - key))
    decay = _seconds(z.get(sf2.DECAY_VOL) + z.get(sf2.KEYNUM_TO_DECAY) * (60 - key))
    rel = _seconds(z.get(sf2.RELEASE_VOL))
    sustain_db = min(max(z.get(sf2.SUSTAIN_VOL), 0), 1440) / 10.0
    decay_from = delay + attack + hold
    # t is increasing: the release starts at one index, the ramp reaches 1 at another
    # (two samples past delay + attack, so the clip gives 1.0 beyond them)
    i = int(np.searchsorted(t, release))
    head = min(n, int((delay + attack) * rate) + 2)
    att = np.empty(n)
    upto = min(i + 1, n)
    np.minimum(np.clip(t[:upto] - decay_from, 0.0, None) * 100.0 / decay, sustain_db, out=att[:upto])
    ramp = np.clip((t[:head] - delay) / attack, 0.0, 1.0)
    if i < n:
        att[i:] = att[i] + (t[i:] - release) * 100.0 / rel
        if i < head:  # released during the attack: the factor stays where it was
            ramp = np.concatenate([ramp[:i], np.full(n - i, ramp[i])])
    return att, ramp


def _voice_length(z: sf2.Zone, key: int, release: float, rate: int) -> float:
    """Seconds until the voice has fallen RELEASE_FLOOR_DB (by its decay or its release)."""
    rel = _seconds(z.get(sf2.RELEASE_VOL))
    decay = _seconds(z.get(sf2.DECAY_VOL) + z.get(sf2.KEYNUM_TO_DECAY) * (60 - key))
    before = (
        _seconds(z.get(sf2.DELAY_VOL))
        + _seconds(z.get(sf2.ATTACK_VOL))
        + _seconds(z.get(sf2.HOLD_VOL) + z.get(sf2.KEYNUM_TO_HOLD) * (60 - key))
    )
    sustain_db = min(max(z.get(sf2.SUSTAIN_VOL), 0), 1440) / 10.0
    by_decay = before + decay * RELEASE_FLOOR_DB / 100.0 if sustain_db >= RELEASE_FLOOR_DB else np.inf
    return float(min(by_decay, release + rel * RELEASE_FLOOR_DB / 100.0))


def _zone_audio(z: sf2.Zone, pool: np.ndarray, voice: Voice, rate: int) -> np.ndarray:
    s = z.sample
    start = s.start + z.get(sf2.START_OFFSET) + 32768 * z.get(sf2.START_COARSE)
    end = s.end + z.get(sf2.END_OFFSET) + 32768 * z.get(sf2.END_COARSE)
    loop_start = s.loop_start + z.get(sf2.LOOP_START_OFFSET) + 32768 * z.get(sf2.LOOP_START_COARSE) - start
    loop_end = s.loop_end + z.get(sf2.LOOP_END_OFFSET) + 32768 * z.get(sf2.LOOP_END_COARSE) - start
    data = pool[start : end + 1].astype(np.float32) / 32768.0
    if len(data) < 2:
        return np.zeros(0, np.float32)
    root = z.get(sf2.ROOT_KEY) if z.get(sf2.ROOT_KEY) >= 0 else s.root_key
    cents = (voice.pitch - root) * z.get(sf2.SCALE_TUNING) + 100 * z.get(sf2.COARSE_TUNE) + z.get(sf2.FINE_TUNE)
    step = 2.0 ** ((cents + s.correction) / 1200.0) * s.rate / rate
    release = voice.release - voice.start
    n = int(_voice_length(z, voice.pitch, release, rate) * rate)
    looped = z.get(sf2.SAMPLE_MODES) & 1 and 0 <= loop_start < loop_end <= len(data) - 1
    if not looped:
        n = min(n, int((len(data) - 2) / step))
    if n <= 0:
        return np.zeros(0, np.float32)
    pos = np.arange(n) * step
    if looped:
        over = int(np.searchsorted(pos, loop_end))  # pos is increasing
        pos[over:] = loop_start + (pos[over:] - loop_start) % (loop_end - loop_start)
    i = pos.astype(np.int64)
    frac = (pos - i).astype(np.float32)
    before = data[i]
    wave = before + frac * (data[i + 1] - before)
    att, ramp = _envelope_db(z, voice.pitch, n, release, rate)
    att += z.get(sf2.ATTENUATION) / 10.0 + velocity_attenuation_db(voice.velocity) - voice.gain_db
    gain = 10.0 ** (-att / 20.0)
    gain[: len(ramp)] *= ramp
    return wave * gain.astype(np.float32)


def render(voices: tuple[Voice, ...], font: sf2.SoundFont, rate: int = SAMPLE_RATE):
    """(samples, 2) float32 stereo audio of ``voices`` played on ``font``'s piano (its
    bank 0 program 0, else its first preset); performance time 0 at its start,
    the loudest moment peaks at PEAK."""
    preset = font.preset(0, 0)
    mix = np.zeros((0, 2), np.float32)
    used = 0
    for v in voices:
        at = max(int(round(v.start * rate)), 0)
        for z in preset.zones:
            if z.keys[0] <= v.pitch <= z.keys[1] and z.velocities[0] <= v.velocity <= z.velocities[1]:
                audio = _zone_audio(z, font.samples, v, rate)
                end = at + len(audio)
                if end > len(mix):  # grow by doubling: voices are mixed in as they are made
                    grown = np.zeros((max(end, 2 * len(mix)), 2), np.float32)
                    grown[: len(mix)] = mix
                    mix = grown
                theta = (min(max(z.get(sf2.PAN), -500), 500) / 1000.0 + 0.5) * np.pi / 2
                mix[at:end, 0] += audio * np.float32(np.cos(theta))
                mix[at:end, 1] += audio * np.float32(np.sin(theta))
                used = max(used, end)
    mix = mix[:used]
    peak = float(np.abs(mix).max()) if len(mix) else 0.0
    if peak > 0.0:
        mix *= PEAK / peak
    return mix
