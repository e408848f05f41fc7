"""mjtire.theory: Persson's rubber friction theory from first principles.

Road roughness C(q) (:mod:`.roughness`), the compound's modulus E(omega, T)
(:mod:`.modulus`), contact mechanics P(q), G(q), q_m (:mod:`.contact`), the steady
cold and hot friction branches (:mod:`.friction`), the flash temperature
(:mod:`.flash`, :mod:`.transient`), the single-block check of the cold-hot law
(:mod:`.single_block`), the branches CSV writer and CLI (:mod:`.branches_io`,
:mod:`.cli`) and figures (:mod:`.figures`, matplotlib imported lazily).
"""
from .friction import Branches, FrictionTheory, Thermal
from .modulus import (
    ArrheniusShift,
    PronyModulus,
    TabulatedModulus,
    WLFShift,
    load_dma_table,
    passenger_tread,
    prony_from_spectrum,
)
from .roughness import SelfAffineRoughness, TabulatedRoughness, from_profile_1d, from_profile_2d, load_table, passenger_asphalt
from .single_block import SingleBlockParams, SingleBlockResult, single_block_check

__all__ = [
    "SelfAffineRoughness", "TabulatedRoughness", "from_profile_1d", "from_profile_2d", "load_table",
    "passenger_asphalt", "WLFShift", "ArrheniusShift", "PronyModulus", "TabulatedModulus",
    "passenger_tread", "prony_from_spectrum", "load_dma_table", "FrictionTheory", "Thermal", "Branches",
    "SingleBlockParams", "SingleBlockResult", "single_block_check",
]
