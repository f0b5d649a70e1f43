"""Sensor encoders and the steering decoder (thesis ch. 5.3–5.4, SPEC §3.3–3.4).

Rates in Hz and times in ms (the SNN's units), distances in m, angles in rad.
"""

from snakelab.coding.decoder import DecoderParams, SteeringDecoder, bias_to_radius
from snakelab.coding.encoders import (DVSEncoder, DVSParams, ImageRateParams, ProximityEncoder,
                                      ProximityParams, dvs_events, image_to_rates, proximity_input)

__all__ = ["ImageRateParams", "image_to_rates", "ProximityParams", "ProximityEncoder",
           "proximity_input", "dvs_events", "DVSParams", "DVSEncoder", "DecoderParams",
           "SteeringDecoder", "bias_to_radius"]
