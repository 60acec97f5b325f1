"""The networks: time embedding τ, variational codes (sequence β / action α) and their composition, the MLP and
Transformer decoders, and the ACTOR baseline's CVAE (model/actor.py)."""

from inrmotion.model.codes import COMPOSITIONS, VariationalCodes, code_dim, compose
from inrmotion.model.decoders import MLPDecoder, OutputScaling, TransformerDecoderModel, build_decoder
from inrmotion.model.embedding import time_embedding, time_frequencies

__all__ = [
    "COMPOSITIONS", "VariationalCodes", "code_dim", "compose", "MLPDecoder", "OutputScaling",
    "TransformerDecoderModel", "build_decoder", "time_embedding", "time_frequencies",
]
