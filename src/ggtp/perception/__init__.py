"""Safety perception: a loaded risk model that turns a scene into a SafetyNotice."""

from ggtp.perception.incremental import IncrementalMonitor
from ggtp.perception.monitor import Assessment, RiskMonitor, default_checkpoint
from ggtp.perception.notice import HazardousEdge, HazardousObject, SafetyNotice

__all__ = [
    "Assessment",
    "HazardousEdge",
    "HazardousObject",
    "IncrementalMonitor",
    "RiskMonitor",
    "SafetyNotice",
    "default_checkpoint",
]
