from cogmap.data.joint import JointDataModule
from cogmap.data.modules import MapDataModule, NavigationDataModule, SequenceDataModule

__all__ = ["MapDataModule", "NavigationDataModule", "SequenceDataModule", "JointDataModule"]
