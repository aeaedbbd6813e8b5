# Navigation pairs: a start vision and a goal map drawn independently (Section 5.2).
name: navigation
datamodule:
  _target_: cogmap.data.NavigationDataModule
  n_train: ${data.n_nav_train}
  n_val: ${data.n_nav_val}
