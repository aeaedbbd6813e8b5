from cogmap.stages.joint import JointPredictionStage
from cogmap.stages.map import MapStage
from cogmap.stages.navigate import NavigateStage
from cogmap.stages.prediction import PredictionStage
from cogmap.stages.room_test import RoomTest
from cogmap.stages.walls import WallsStage

__all__ = ["PredictionStage", "JointPredictionStage", "MapStage", "NavigateStage", "RoomTest",
           "WallsStage"]
