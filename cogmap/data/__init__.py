from cogmap.data.joint import JointDataModule
from cogmap.data.modules import (HearingDataModule, MapDataModule, NavigationDataModule,
                                 SequenceDataModule, TouchDataModule, VisionDataModule)

__all__ = ["VisionDataModule", "HearingDataModule", "TouchDataModule", "MapDataModule",
           "NavigationDataModule", "SequenceDataModule", "JointDataModule"]
