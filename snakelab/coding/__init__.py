"""Sensor encoders and the steering decoder (thesis §5.3–5.4, ch. 6).

The sensors (:mod:`snakelab.sim2d`) produce frames and readings; this package turns them into
spikes and rates for the SNN, and the output spikes back into a steering bias;
:mod:`snakelab.coding.adapters` makes the encoders stages of a controller stack (an
observation entry in, rates out). Rates in Hz and
times in ms (the SNN's units), distances in m, angles in rad.
"""

from snakelab.coding.adapters import EventRateEncoder, MaskEncoder, ProximityInput
from snakelab.coding.decoder import DecoderParams, SteeringDecoder, bias_to_radius
from snakelab.coding.encoders import (DVSEncoder, DVSEncoderParams, EventAccumulator,
                                      ImageRateParams, ProximityEncoder, ProximityEncoderParams,
                                      image_to_rates, proximity_input)

__all__ = ["ImageRateParams", "image_to_rates", "ProximityEncoderParams", "ProximityEncoder",
           "proximity_input", "EventAccumulator", "DVSEncoderParams", "DVSEncoder",
           "DecoderParams", "SteeringDecoder", "bias_to_radius",
           # the encoders as stages of a controller stack (coding.adapters)
           "EventRateEncoder", "MaskEncoder", "ProximityInput"]
