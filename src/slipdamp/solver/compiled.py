"""Compiled helpers both time loops share: the anti-alias filter and the record's channels.

The channel functions are those of record/schema.py, compiled for the kernels,
so the layout of the filtered block is defined once.
"""

from __future__ import annotations

import numba

from ..record import schema

#: channel of component c of pair p's tangential relative displacement (schema.slip_channel)
slip_channel = numba.njit(inline="always")(schema.slip_channel)
#: channel of component c of pair p's friction force (schema.friction_channel)
friction_channel = numba.njit(inline="always")(schema.friction_channel)
#: channel of pair p's pressure (schema.pressure_channel)
pressure_channel = numba.njit(inline="always")(schema.pressure_channel)

#: filter states below this are set to zero (see :func:`antialias_step`)
SUBNORMAL_FLUSH = 1e-200


@numba.njit(cache=True, error_model="numpy")
def antialias_step(x, sos, zi, y):
    """y = the anti-alias filtered x for every channel, one step.

    Second-order sections ``sos`` (scipy layout: b0, b1, b2, a0 = 1, a1, a2) in
    transposed direct form II, states ``zi`` (n_channels, n_sections, 2).
    States below SUBNORMAL_FLUSH are set to zero: the flush changes the output
    by less than 1e-200 of the signal scale and avoids subnormal arithmetic (a
    channel fed zeros, an open pair's force, decays into subnormal numbers,
    which are about 100x slower on x86).
    """
    n_sec = sos.shape[0]
    for ch in range(x.shape[0]):
        s = x[ch]
        for k in range(n_sec):
            b0, b1, b2 = sos[k, 0], sos[k, 1], sos[k, 2]
            a1, a2 = sos[k, 4], sos[k, 5]
            out = b0 * s + zi[ch, k, 0]
            zi[ch, k, 0] = b1 * s - a1 * out + zi[ch, k, 1]
            zi[ch, k, 1] = b2 * s - a2 * out
            if abs(zi[ch, k, 0]) < SUBNORMAL_FLUSH:
                zi[ch, k, 0] = 0.0
            if abs(zi[ch, k, 1]) < SUBNORMAL_FLUSH:
                zi[ch, k, 1] = 0.0
            s = out
        y[ch] = s
