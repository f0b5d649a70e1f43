"""Sensor encoders and the steering decoder (thesis §5.3–5.4, ch. 6).

The sensors (:mod:`snakelab.sim2d`) produce frames and readings; this package turns them into
spikes and rates for the SNN, and the output spikes back into a steering bias. Rates in Hz and
times in ms (the SNN's units), distances in m, angles in rad.
"""

from snakelab._compat import moved
from snakelab.coding.decoder import DecoderParams, SteeringDecoder, bias_to_radius
from snakelab.coding.encoders import (DVS_NORMALISATIONS, DVSEncoder, DVSEncoderParams,
                                      EventAccumulator,
                                      ImageRateParams, ProximityEncoder, ProximityEncoderParams,
                                      image_to_rates, proximity_input)

__all__ = ["ImageRateParams", "image_to_rates", "ProximityEncoderParams", "ProximityEncoder",
           "proximity_input", "EventAccumulator", "DVSEncoderParams", "DVSEncoder", "DVS_NORMALISATIONS",
           "DecoderParams", "SteeringDecoder", "bias_to_radius"]

# old names, kept for one release (DeprecationWarning); dvs_events is the DVS sensor's
# (snakelab.sim2d.dvs, a higher floor), imported only when the old name is used
__getattr__ = moved(__name__, {
    "ProximityParams": "snakelab.coding:ProximityEncoderParams",
    "DVSParams": "snakelab.coding:DVSEncoderParams",
    "dvs_events": "snakelab.sim2d",
})
