"""Neural networks of the cognitive-map model (plain torch modules)."""
from .change_argmax_generator import ChangeArgmaxMotionGenerator
from .change_score_generator import ChangeScoreMotionGenerator
from .cogmap_net import CogMap
from .conv import ConvDecoder, ConvEncoder
from .displacement_generator import DisplacementMotionGenerator
from .keypoint_generator import KeypointMotionGenerator
from .layers import LoopPadConv2d, conv3x3
from .mlp import MLPDecoder, MLPEncoder
from .motion_generator import MotionGenerator
from .motion_outcome import MotionOutcome
from .navigation import NavigationModule
from .shared_lstm import SharedLSTM, sample_keep_mask
from .soft_argmax_generator import SoftArgmaxMotionGenerator
from .state_displacement_generator import StateDisplacementMotionGenerator

__all__ = [
    "ChangeArgmaxMotionGenerator",
    "ChangeScoreMotionGenerator",
    "CogMap",
    "ConvEncoder",
    "ConvDecoder",
    "DisplacementMotionGenerator",
    "KeypointMotionGenerator",
    "LoopPadConv2d",
    "conv3x3",
    "MLPEncoder",
    "MLPDecoder",
    "MotionGenerator",
    "MotionOutcome",
    "NavigationModule",
    "SharedLSTM",
    "SoftArgmaxMotionGenerator",
    "StateDisplacementMotionGenerator",
    "sample_keep_mask",
]
