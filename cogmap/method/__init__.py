"""What a run does, as typed objects: the method (the paper's choices and ours), the paper's
ablations, the research probes, and the method's own computations from the correspondence
places (`pairs`)."""
from cogmap.method.ablation import Ablation
from cogmap.method.choices import Method
from cogmap.method.diagnostic import Diagnostic
from cogmap.method.typed import as_dataclass

__all__ = ["Ablation", "Diagnostic", "Method", "as_dataclass"]
