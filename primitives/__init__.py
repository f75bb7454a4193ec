"""Skills: each primitive's spec, the learners that train it, the registry and the ONNX export."""

from primitives import forward_to_goal, reverse, stop, turn
from primitives.export import OnnxPolicy, load
from primitives.registry import get_spec, primitive_names, register_primitive
from primitives.spec import Condition, PrimitiveSpec

__all__ = [
    "Condition",
    "reverse",
    "stop",
    "turn",
    "OnnxPolicy",
    "PrimitiveSpec",
    "forward_to_goal",
    "get_spec",
    "load",
    "primitive_names",
    "register_primitive",
]
