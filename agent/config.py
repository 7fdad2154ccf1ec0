"""Agent configuration: the paper's ablation switches and the recovery budgets.

RIK (relaxed IK), CFP (collision-free planning) and FDR (failure detection and
recovery) are flags of one code path; ``Variant`` names the paper's Table V settings:
V1 = RIK only, V2 = RIK + CFP, V3 = RIK + CFP + FDR (the full system).
"""

from __future__ import annotations

from enum import Enum
from typing import Optional

from pydantic import BaseModel, ConfigDict, Field

from unimanip.errors import ConfigError


class Variant(str, Enum):
    V1 = "V1"
    V2 = "V2"
    V3 = "V3"


_VARIANT_FLAGS = {Variant.V1: (True, False, False), Variant.V2: (True, True, False),
                  Variant.V3: (True, True, True)}


class AgentConfig(BaseModel):
    """Switches and budgets of one agent run (the defaults are the full system, V3)."""

    model_config = ConfigDict(extra="forbid")

    rik: bool = Field(True, description="Relaxed IK (else strict tolerances only).")
    cfp: bool = Field(True, description="Collision-free planning through the occupancy "
                      "(else straight lines).")
    fdr: bool = Field(True, description="Failure detection and recovery: verify every op, "
                      "reflect and repair on failure (else open loop).")
    max_brain_retries: int = Field(2, ge=0, le=10, description="Re-asks of a brain whose "
                                   "answer did not validate, per request.")
    max_repairs_per_op: int = Field(2, ge=0, le=10)
    max_reflections: int = Field(5, ge=0, le=50, description="Reflections per episode.")
    max_replans: int = Field(2, ge=0, le=10)
    max_looks_for_missing: int = Field(1, ge=0, le=5, description="Extra scans before a "
                                       "command naming an unseen object is refused.")
    reperceive_after_release: bool = Field(True, description="Visual-semantic verification "
                                           "of placements (re-perceive the container).")
    speed_scale: float = Field(0.4, gt=0, le=1)
    carry_speed_scale: float = Field(0.12, gt=0, le=1)
    memory: bool = Field(True, description="Store reflections in the long-term memory and "
                         "retrieve them for reflect.")
    memory_dir: Optional[str] = None
    seed: int = 0

    @classmethod
    def for_variant(cls, variant: "Variant | str", **overrides) -> "AgentConfig":
        try:
            v = Variant(str(variant).upper())
        except ValueError:
            raise ConfigError(f"unknown variant {variant!r}; choose V1 (RIK), V2 (RIK + CFP) "
                              "or V3 (RIK + CFP + FDR, the full system)") from None
        rik, cfp, fdr = _VARIANT_FLAGS[v]
        return cls(rik=rik, cfp=cfp, fdr=fdr, **overrides)

    @property
    def variant(self) -> str:
        for v, flags in _VARIANT_FLAGS.items():
            if flags == (self.rik, self.cfp, self.fdr):
                return v.value
        return f"custom(rik={self.rik}, cfp={self.cfp}, fdr={self.fdr})"
